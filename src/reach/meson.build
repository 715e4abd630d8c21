# closed-loop reachability (verify): intervals with outward rounding, their gradients, the
# plant's Taylor series, the controller over a box, the Lohner set, the split search on
# threads. Pure computation: no files.
reach_ival_lib = static_library('qt_reach_ival', 'ival.c',
  include_directories: inc,
  dependencies: [m_dep],
)
reach_ival_dep = declare_dependency(link_with: reach_ival_lib, include_directories: inc,
  dependencies: [m_dep])
reach_lib = static_library('qtreach', 'plant.c', 'model.c', 'rset.c', 'reach.c', 'sample.c',
  include_directories: inc,
  c_args: core_opt,
  dependencies: [reach_ival_dep, verify_dep, core_dep, thread_dep, m_dep],
)
reach_dep = declare_dependency(link_with: reach_lib, include_directories: inc,
  dependencies: [reach_ival_dep, verify_dep, core_dep, thread_dep, m_dep])
