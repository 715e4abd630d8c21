# verify-net: the bounds against sampled networks, the search's verdicts, the property and its
# VNN-LIB text (suite verify; the search on threads also in suite threads), and the command
test_verify = executable('test_verify', 'test_verify.c',
  include_directories: [inc, include_directories('..')],
  dependencies: [verify_dep],
)
test('verify', test_verify, suite: 'verify', timeout: 120)
test('verify_threads', test_verify, args: ['threads'], suite: ['verify', 'threads'])
if have_nn
  test('verify_cli', find_program('test_verify_cli.sh'),
    args: [quadtether.full_path(), meson.project_source_root()],
    depends: quadtether,
    suite: 'verify',
    timeout: 120,
  )
endif
