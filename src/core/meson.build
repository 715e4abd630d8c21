# the model, integrator and control: libc, libm and the network evaluator, no I/O
core_lib = static_library('qtcore',
  'types.c', 'events.c', 'dynamics.c', 'pid.c', 'mixer.c', 'control.c', 'nnctrl.c',
  'ctrlreg.c', 'shield.c',
  'disturb.c', 'scenario.c', 'contact.c', 'safety.c', 'sim.c', 'simbare.c', 'simbatch.c', 'numfmt.c',
  include_directories: inc,
  # errno from libm is never read here; without it sqrt inlines and sin/cos pair up
  c_args: cc.get_supported_arguments(['-fno-math-errno'] + core_opt) +
    (sleef_dep.found() ? ['-DQT_HAVE_SLEEF=1'] : []),
  dependencies: [m_dep, nn_eval_dep],
)
core_dep = declare_dependency(link_with: core_lib, include_directories: inc,
  dependencies: [m_dep, nn_eval_dep])
