# live sessions that replay: the session file's writer, its strict reader and the replay
# driver; the core and the sim's command table, and the network loader's SHA-256 (nettle) for
# the embedded texts when this build has it
session_deps = [sim_dep, io_dep]
session_args = []
if is_variable('nn_load_dep')
  session_deps += nn_load_dep
  session_args += '-DQT_HAVE_NN=1'
endif
session_lib = static_library('qtsession',
  'session.c', 'read.c', 'hash.c',
  include_directories: inc,
  c_args: session_args,
  dependencies: session_deps,
)
session_dep = declare_dependency(link_with: session_lib, dependencies: session_deps)
