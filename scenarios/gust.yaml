# gust: the package hangs 5 m below the drone when a 6 m/s gust blows through, on top of a
# light seeded turbulence; drag acts on both bodies. The cascade holds the drone and damps
# the swing the gust leaves.
#   quadtether run --scenario gust
scenario:
  name: gust
  description: a 6 m/s gust while the package hangs 5 m low; drag on both bodies
  steps:
    - {wait: 2}
    - {move: 6, l: 5.0}                      # lower the package
    - {wait: 14}                             # the gust comes at 10 s

disturbances:
  gusts:
    - {t: 10.0, duration: 3.0, x: 6.0, z: 0.0}
  turbulence:
    sigma: 0.3             # [m/s]
    tau: 2.0               # [s]
  drag:
    quad_linear: 0.1
    quad_quadratic: 0.05
    payload_linear: 0.02
    payload_quadratic: 0.03

world:
  ground: 0.0

initial:
  x_q: 0.0
  z_q: 8.0
  l: 1.0

reference:
  x: 0.0
  z: 8.0
  l: 1.0

sim:
  duration: 22.0
