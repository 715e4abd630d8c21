# quadtether: the default scenario.
# The drone hovers at 5 m with the package on 1 m of rope, then flies 2 m to the
# right, climbs 1 m and pays the rope out to 1.5 m, all at once.
# Units are SI; angles are in radians. Every key is optional: a key left out takes
# the built-in value shown here. An unknown or misspelt key is an error.

model:
  m_q: 1.5                 # quad mass [kg]
  I_q: 0.03                # quad pitch inertia [kg m^2]
  m_p: 0.5                 # payload mass [kg]
  g: 9.81                  # gravitational acceleration [m/s^2]
  d: 0.2                   # arm, centre of mass to rotor thrust line [m]
  tension: exact           # rope tension: exact (closed form) | iterate (the seed's iteration)
  tension_iterations: 2    # passes per step when tension is iterate [-], 2..1000
  tension_check: false     # also run the seed's iteration beside the exact tension and
                           # report where it would diverge (an event; the run goes on)

winch:
  model: first_order       # first_order (l'' = omega (u_l - l')) | algebraic (l' = u_l)
  omega: 10.0              # first-order winch bandwidth [1/s]
  rate_max: 0.5            # largest |u_l| [m/s]
  length_min: 0.2          # shortest rope [m]
  length_max: 10.0         # longest rope [m]

rotors:
  thrust_max: 8.0          # per-rotor thrust limit [N]; hover needs 4.9 N each

world:
  tether: slack            # slack: a rope that goes slack and snaps taut | taut: always
                           # taut, as the seed assumes (Q < 0 is only reported)
  ground: none             # ground height [m], or none; the delivery scenarios use 0
  gear: 0.3                # drone centre of mass above the ground when landed [m]
  crash_speed: 1.5         # touching the ground faster than this is a crash [m/s]
  friction: 0.6            # payload-ground friction coefficient [-]
  restitution: 0.0         # rope snapping taut: 0 inelastic .. 1 elastic [-]
  pad_x: 0.0               # take-off and landing pad [m]
  target_x: 0.0            # delivery target on the ground [m]
  hook_mass: 0.05          # what the rope carries after the package is released [kg]

initial:                   # state at t = 0; any key left out starts at 0 (l at reference.l)
  x_q: 0.0                 # quad x [m]
  z_q: 5.0                 # quad z, up [m]
  theta: 0.0               # pitch, counter-clockwise [rad]
  xdot_q: 0.0              # [m/s]
  zdot_q: 0.0              # [m/s]
  thetadot: 0.0            # [rad/s]
  l: 1.0                   # rope length [m]
  phi: 0.0                 # swing from vertical, > 0 payload to +x [rad]
  ldot: 0.0                # rope rate [m/s]; with winch.model: algebraic, equal to the
                           # first u_l for a smooth start, else the rope impulse acts at t = 0
  phidot: 0.0              # [rad/s]

reference:                 # what the controller holds
  x: 2.0                   # quad x [m]
  z: 6.0                   # quad z [m]
  l: 1.5                   # rope length [m]

sim:
  dt: 0.001                # RK4 step [s]
  duration: 10.0           # run length [s]
  control_dt: 0.001        # controller period [s], a whole multiple of dt
  seed: 1                  # random turbulence and sensor noise: same seed, same run [-]

controller:
  type: pid                # pid | open_loop | nn
  inputs: ""               # open_loop: CSV t,T1,T2,T3,T4,u_l, relative to this file
  nn:                      # a network (README "Neural-network controllers"); unrelated to
                           # controller.inputs above. With type pid and a model given, the
                           # cascade flies until n (dashboard) or a scenario step hands over
    model: ""              # .onnx or .nnet, relative to this file ("" = no network)
    inputs: []             # signals it reads, e.g. [e_x, xdot_q, phi, phidot]
    input_offset: []       # network input i = (signal_i - offset_i) / scale_i; [] = all 0
    input_scale: []        # [] = all 1
    outputs: []            # commands it gives, e.g. [theta_ref]; the cascade flies the rest
    output_offset: []      # command j = offset_j + scale_j * y_j; [] = all 0
    output_scale: []       # [] = all 1
    period: 0.0            # seconds between evaluations, a multiple of control_dt (0 = it)
  pid:
    # kp, ki, kd >= 0: the signs live in the cascade. out_min/out_max limit the
    # output; tf [s] low-passes the derivative term (0 = off).
    x:                     # x error [m] -> tilt toward +x [rad]
      kp: 0.2
      ki: 0.0
      kd: 0.35
      out_min: -0.35
      out_max: 0.35
      tf: 0.0
    z:                     # z error [m] -> thrust above hover [N]
      kp: 25.0
      ki: 1.0
      kd: 12.0
      out_min: -10.0
      out_max: 10.0
      tf: 0.0
    theta:                 # pitch error [rad] -> torque [N m]
      kp: 18.0
      ki: 0.0
      kd: 1.2
      out_min: -3.0
      out_max: 3.0
      tf: 0.0
    phi:                   # swing [rad] -> tilt toward the payload [rad]
      kp: 1.0
      ki: 0.0
      kd: 0.4
      out_min: -0.3
      out_max: 0.3
      tf: 0.0
    l:                     # rope length error [m] -> winch command [m/s]
      kp: 3.0
      ki: 0.0
      kd: 0.0
      out_min: -1.0
      out_max: 1.0
      tf: 0.0
  shield:                  # the runtime shield (README "Safety assurance"): the controller
                           # flies while a look-ahead says it keeps within the limits; the
                           # fallback takes over before a rule would break, and hands back
    enabled: false         # g toggles it in the dashboard
    fallback: pid          # pid (the cascade) | hold (the cascade holding the position)
    horizon: 1.0           # look-ahead [s]
    margin: 0.8            # the prediction must keep within this share of each safety limit
    recover: 1.0           # predicted safe this long before the controller flies again [s]
    dt: 0.005              # step of the look-ahead [s]; it or control_dt a multiple of the other
    fallback_gains: {}     # the fallback's PID gains, as controller.pid (default: those in force)

disturbances:              # all off here; the gust scenario turns some on
  wind:
    x: 0.0                 # mean wind [m/s]
    z: 0.0                 # [m/s]
  gusts: []                # [{t: start [s], duration: [s], x: peak [m/s], z: peak [m/s]}],
                           # each a 1 - cos bump
  turbulence:
    sigma: 0.0             # random wind, standard deviation per axis [m/s]
    tau: 1.0               # its correlation time [s]
  drag:                    # force = -(linear + quadratic |v - wind|) (v - wind)
    quad_linear: 0.0       # [N s/m]
    quad_quadratic: 0.0    # [N s^2/m^2]
    payload_linear: 0.0    # [N s/m]
    payload_quadratic: 0.0 # [N s^2/m^2]
  rope_damping: 0.0        # damps the swing between drone and payload [N s/m]
  noise:                   # Gaussian sensor noise, standard deviation per measurement
    x_q: 0.0               # [m]
    z_q: 0.0               # [m]
    theta: 0.0             # [rad]
    xdot_q: 0.0            # [m/s]
    zdot_q: 0.0            # [m/s]
    thetadot: 0.0          # [rad/s]
    l: 0.0                 # [m]
    phi: 0.0               # [rad]
    ldot: 0.0              # [m/s]
    phidot: 0.0            # [rad/s]
    Q: 0.0                 # tension [N]
  sensor_delay: 0.0        # the controller sees the state this late [s]
  actuator_delay: 0.0      # commands act this late [s]
  rotor_tau: 0.0           # first-order rotor thrust lag [s], 0 = instant

safety:                    # each violation is an event with start, end and peak
  swing_max: 0.2618        # largest |phi| with a package in the air [rad] (15 deg)
  tension_min: 0.5         # least tension with a package in the air [N] (slack)
  tension_max: 15.0        # winch overload limit [N]
  tilt_max: 0.6109         # largest |theta| [rad] (35 deg)
  altitude_min: 0.5        # least drone height above the ground, off the pad [m]
  pad_radius: 1.0          # around world.pad_x, where altitude_min does not apply [m]
  touchdown_speed_max: 0.5 # fastest payload speed reaching the ground [m/s]
  saturation_time_max: 1.0 # longest stretch with an actuator at a limit [s]
  action: warn             # on a violation: warn | hold (freeze the references, hover) |
                           # abort (stop the run, exit 1)

scenario:                  # a schedule of references; none here (see scenarios/)
  name: default
  description: fly 2 m right, climb 1 m and pay the rope out to 1.5 m, all at once
  touchdown_fraction: 0.5  # the package is down when the tension stays below this
  touchdown_time: 0.2      # share of m_p g for this long [s]
  touchdown_slack: 0.3     # rope paid out beyond where the lowering stopped [m]
  steps: []                # [{wait: s} | {move: s, x: m, z: m, l: m, until: touchdown},
                           #  release: true, set: {phi.kd: 0.4}]

dashboard:
  ref_step: 0.5            # x / z reference step per arrow key [m]
  rope_step: 0.1           # rope reference step per [ or ] [m]
  refresh_hz: 30           # screen refresh [Hz]
  speed: 1.0               # initial real-time factor, 0.1..10
  record_session: true     # write sessions/<config>-<UTC time>.yaml beside this file as it
                           # flies (README, Sessions): replay with run/render/live --replay

render:
  width: 1280              # frame width [px], even
  height: 720              # frame height [px], even
  fps: 30                  # frames per second of simulated time [1/s]
  out_dir: frames          # folder for frame_000000.png ...
  png_compression: 1       # zlib level 0 (none) .. 9 (smallest, slowest)
  antialias: 0             # multisamples on top of the analytic edges: 0 (none, fastest), 2, 4,
                           # 8, 16 [-]; llvmpipe allows at most 4, and 4 costs about 3x the time
  camera: fixed            # fixed (fitted to the scenario) | follow (the drone)
  hud: true                # time, tension, swing, rope and events overlay
  plot: true               # strip plot of tension and swing
  plot_wind: auto          # wind-speed trace in the strip plot: auto (when any wind is
                           # configured) | on | off
  trail: 3.0               # payload trail length [s]

env:                       # the Python environments (README "Python and training")
  reward:                  # default reward per step = -(x e_x^2 + z e_z^2 + l e_l^2
                           #   + phi phi^2 + effort sum y_j^2); e_* = measured minus reference
    x: 1.0                 # weight of the squared x error [1/m^2]
    z: 1.0                 # weight of the squared z error [1/m^2]
    l: 1.0                 # weight of the squared rope length error [1/m^2]
    phi: 1.0               # weight of the squared swing angle [1/rad^2]
    effort: 0.001          # weight of the squared raw network outputs y [-]

campaign:                  # quadtether campaign (README "Safety assurance"); its --runs,
                           # --seed and --vary win over these
  runs: 0                  # flights (0: none given, --runs is needed)
                           # seed: run i flies with seed + i (default: sim.seed)
  vary: []                 # the sampled keys, KEY=DIST as --vary spells them, one a line:
                           #   - disturbances.gusts[0].x=uniform(0,10)
                           #   - model.m_p=normal(0.5,0.05)
