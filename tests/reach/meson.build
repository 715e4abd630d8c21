# the interval arithmetic: every operation against MPFR and MPFI at 200 bits (long double
# without MPFI), its tightness against MPFI at 53 bits; `test_ival bench` prints its cost
ival_test_args = have_mpfi ? ['-DQT_TEST_MPFI=1'] : []
if get_option('b_sanitize') != 'none'
  ival_test_args += '-DQT_IVAL_SANITIZED=1'
endif
test_ival = executable('test_ival', 'test_ival.c',
  include_directories: [inc, include_directories('..')],
  c_args: ival_test_args,
  dependencies: [reach_ival_dep],
)
test('ival', test_ival, suite: 'reach', timeout: 120)
benchmark('ival_bench', test_ival, args: ['bench'], suite: 'reach')
if have_mpfi
  # the libm backend too, built here from the same source without MPFI, checked against MPFI
  ival_libm_lib = static_library('qt_reach_ival_libm', '../../src/reach/ival.c',
    include_directories: inc,
    c_args: cc.get_supported_arguments(['-fno-math-errno'] + core_opt),
    dependencies: [m_dep],
  )
  test_ival_libm = executable('test_ival_libm', 'test_ival.c',
    include_directories: [inc, include_directories('..')],
    c_args: ival_test_args,
    link_with: ival_libm_lib,
    dependencies: [mpfi_lib, mpfr_dep, m_dep],
  )
  test('ival_libm', test_ival_libm, suite: 'reach', timeout: 120)
  benchmark('ival_libm_bench', test_ival_libm, args: ['bench'], suite: 'reach')
endif

# the engine's step against the core's model (dynamics.c): the series, one step's enclosures
# and Jacobian against a fine RK4 flow, the set's map against sampled points
test_reach = executable('test_reach', 'test_reach.c',
  include_directories: [inc, include_directories('..')],
  dependencies: [reach_dep],
)
test('reach_step', test_reach, suite: 'reach', timeout: 120)

# quadtether verify on the three cases (controllers/reach_*.yaml) at reduced horizons: the
# enclosure against 1,000 simulated flights, case C falsified and replayed, the files, bad
# input; the threads' part also in suite threads
if have_nn
  test('reach_verify', find_program('test_reach_cli.sh'),
    args: [quadtether.full_path(), meson.project_source_root()],
    depends: quadtether,
    suite: 'reach',
    timeout: 600,
  )
  test('reach_verify_threads', find_program('test_reach_cli.sh'),
    args: [quadtether.full_path(), meson.project_source_root(), 'threads'],
    depends: quadtether,
    suite: ['reach', 'threads'],
    timeout: 600,
  )
endif
