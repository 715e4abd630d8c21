# one capture of a Sim for every viewer: core only, so the renderer can take it without threads
snap_lib = static_library('qtsnap',
  'snapshot.c',
  include_directories: inc,
  dependencies: [core_dep],
)
snap_dep = declare_dependency(link_with: snap_lib, dependencies: [core_dep])

# the real-time simulation thread and its channel to the UI: core and pthreads only
sim_lib = static_library('qtsim',
  'channel.c', 'cmd.c', 'simthread.c',
  include_directories: inc,
  dependencies: [snap_dep, thread_dep],
)
sim_dep = declare_dependency(link_with: sim_lib, dependencies: [snap_dep, thread_dep])
