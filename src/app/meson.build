app_src = files('main.c', 'cli.c', 'run.c', 'report.c', 'bench.c')

quadtether = executable('quadtether', app_src,
  include_directories: inc,
  c_args: ['-DQT_VERSION="' + meson.project_version() + '"'],
  dependencies: [config_dep],
  install: true,
)
