# libquadtether: the environments' C API (qtapi.h) over the core and the config, for the
# Python package; the same core as the program, no second model
api_lib = shared_library('quadtether', 'qtapi.c',
  include_directories: inc,
  c_args: app_args,
  dependencies: [config_dep, thread_dep],
  link_args: ['-Wl,--version-script=' + (meson.current_source_dir() / 'qtapi.map')],
  link_depends: 'qtapi.map',
  install: true,
  install_dir: py_pkg_dir,
)
