# the real-time simulation thread and its channel to the UI: core and pthreads only
sim_lib = static_library('qtsim',
  'channel.c', 'simthread.c',
  include_directories: inc,
  dependencies: [core_dep, thread_dep],
)
sim_dep = declare_dependency(link_with: sim_lib, dependencies: [core_dep, thread_dep])
