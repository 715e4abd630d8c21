world:
  ground: 0.0
  tether: slack
initial:
  z_q: -1
