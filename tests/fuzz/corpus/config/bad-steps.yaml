scenario:
  steps:
    - {move: 1}
    - {wait: 1, move: 2, x: 1}
    - {set: {phi.kd: 0, x.kq: 1}}
disturbances:
  gusts:
    - {t: 1, duration: 0, x: 1}
