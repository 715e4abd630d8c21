# libquadtether: the environments' C API (qtapi.h) over the core and the config, for the
# Python package; the same core as the program, no second model
api_lib = shared_library('quadtether', 'qtapi.c',
  include_directories: inc,
  c_args: app_args,
  dependencies: [config_dep, thread_dep],
  gnu_symbol_visibility: 'default',
  install: true,
  install_dir: py_pkg_dir,
)
