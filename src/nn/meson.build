# the network evaluator: pure, and allocation-free once a Net is set up; libm only
nn_eval_lib = static_library('qtnneval', 'net.c',
  include_directories: inc,
  c_args: cc.get_supported_arguments(['-fno-math-errno'] + core_opt),
  dependencies: m_dep,
)
nn_eval_dep = declare_dependency(link_with: nn_eval_lib, include_directories: inc,
  dependencies: m_dep)
