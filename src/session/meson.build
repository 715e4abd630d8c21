# live sessions that replay: the session file's writer, its strict reader and the replay
# driver; the core and the sim's command table, and nettle for the embedded texts' SHA-256
session_deps = [sim_dep]
session_args = []
if nettle_dep.found()
  session_deps += nettle_dep
  session_args += '-DQT_HAVE_NETTLE=1'
endif
session_lib = static_library('qtsession',
  'session.c', 'read.c', 'hash.c',
  include_directories: inc,
  c_args: session_args,
  dependencies: session_deps,
)
session_dep = declare_dependency(link_with: session_lib, dependencies: session_deps)
