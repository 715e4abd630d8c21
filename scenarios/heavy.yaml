# heavy: a 2 kg package under a 1.5 kg drone. The exact tension flies it; the seed's
# quasi-static iteration cannot (its slope m_p/m_q = 1.33 > 1): tension_check runs it
# beside the exact solve and marks where it diverges. To see it stop the run instead:
#   quadtether run --scenario heavy --set model.tension=iterate
scenario:
  name: heavy
  description: a payload heavier than the drone; the seed's iteration fails, the exact solve flies
  steps:
    - {wait: 1}
    - {move: 3, x: 3}
    - {wait: 4}
    - {move: 3, l: 2.0}
    - {wait: 3}
    - {move: 3, x: 0, z: 6}
    - {wait: 5}

model:
  m_p: 2.0                 # heavier than the drone [kg]
  tension: exact
  tension_check: true

rotors:
  thrust_max: 14.0         # hover now needs 8.6 N per rotor [N]

safety:
  tension_max: 30.0        # a winch rated for the heavy package [N]

initial:
  x_q: 0.0
  z_q: 5.0
  l: 1.0

reference:
  x: 0.0
  z: 5.0
  l: 1.0

sim:
  duration: 22.0
