# the session file (writer, strict reader, replay driver) without a terminal; the live side
# is tests/dash/session_e2e.sh
test_session = executable('test_session', 'test_session.c',
  include_directories: inc,
  dependencies: [session_dep],
)
test('session', test_session, suite: 'sim')

# a live session's header from the command line's load: the texts the loader parsed
test_session_cli = executable('test_session_cli', 'test_session_cli.c', sesscli_src,
  include_directories: inc,
  c_args: test_args + app_args,
  dependencies: [session_dep, config_dep],
)
test('session_cli', test_session_cli, suite: 'sim')
