# the simulation module without the dashboard: the one capture of a Sim for viewers, and the
# channel and the simulation thread with real threads (suite 'threads', run under
# ThreadSanitizer in CI)

test_snapshot = executable('test_snapshot', 'test_snapshot.c',
  include_directories: inc,
  c_args: test_args,
  dependencies: [snap_dep],
)
test('snapshot', test_snapshot, suite: 'sim')

test_channel = executable('test_channel', 'test_channel.c',
  include_directories: inc,
  dependencies: [sim_dep],
)
# timing checks (real-time pacing) want the machine to themselves
test('channel', test_channel, suite: 'threads', timeout: 120, is_parallel: false)
