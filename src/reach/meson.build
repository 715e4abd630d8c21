# closed-loop reachability (quadtether verify, issue 14): the interval arithmetic (ival.h
# inline, ival.c the elementary functions: MPFI's at 53 bits when found, else libm widened)
mpfi_lib = cc.find_library('mpfi', required: get_option('mpfi'),
  has_headers: ['mpfi.h', 'mpfr.h'])
mpfr_dep = dependency('mpfr', required: get_option('mpfi'))
have_mpfi = mpfi_lib.found() and mpfr_dep.found()
reach_ival_deps = [m_dep]
reach_ival_args = cc.get_supported_arguments(['-fno-math-errno'] + core_opt)
if have_mpfi
  reach_ival_deps += [mpfi_lib, mpfr_dep]
  reach_ival_args += '-DQT_HAVE_MPFI=1'
endif
reach_ival_lib = static_library('qt_reach_ival', 'ival.c',
  include_directories: inc,
  c_args: reach_ival_args,
  dependencies: reach_ival_deps,
)
reach_ival_dep = declare_dependency(link_with: reach_ival_lib, include_directories: inc,
  dependencies: reach_ival_deps)
# the engine: the plant's Taylor series, the controller over a box, the Lohner set, the split
# search on threads, the sampled flights. Pure computation: no files.
reach_lib = static_library('qtreach', 'plant.c', 'model.c', 'rset.c', 'reach.c', 'sample.c',
  include_directories: inc,
  c_args: cc.get_supported_arguments(['-fno-math-errno'] + core_opt),
  dependencies: [reach_ival_dep, verify_dep, core_dep, thread_dep, m_dep],
)
reach_dep = declare_dependency(link_with: reach_lib, include_directories: inc,
  dependencies: [reach_ival_dep, verify_dep, core_dep, thread_dep, m_dep])
