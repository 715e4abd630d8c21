# the network evaluator: pure, and allocation-free once a Net is set up; libm, and SLEEF's
# vector tanh and exp for the AVX2 kernels when it is there
sleef_dep = dependency('sleef', required: get_option('sleef'))
nn_eval_args = cc.get_supported_arguments(['-fno-math-errno'] + core_opt)
if sleef_dep.found()
  nn_eval_args += '-DQT_HAVE_SLEEF=1'
endif
nn_eval_lib = static_library('qtnneval', 'net.c', 'kernels.c',
  include_directories: inc,
  c_args: nn_eval_args,
  dependencies: [m_dep, sleef_dep],
)
nn_eval_dep = declare_dependency(link_with: nn_eval_lib, include_directories: inc,
  dependencies: [m_dep, sleef_dep])
