# the command-line front end; the executable itself is declared at the top level
app_src = files('main.c', 'cli.c', 'run.c', 'report.c', 'bench.c', 'live.c')
app_args = [
  '-DQT_VERSION="' + meson.project_version() + '"',
  '-DQT_DATA_DIR="' + datadir + '"',
  '-DQT_SOURCE_DIR="' + meson.project_source_root() + '"',
]
app_deps = [config_dep]
