# the session file (writer, strict reader, replay driver) without a terminal; the live side
# is tests/dash/session_e2e.sh
test_session = executable('test_session', 'test_session.c',
  include_directories: inc,
  dependencies: [session_dep],
)
test('session', test_session, suite: 'sim')
