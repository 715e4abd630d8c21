# the command-line front end; the executable itself is declared at the top level
app_src = files('main.c', 'cli.c', 'run.c', 'report.c', 'bench.c', 'live.c',
  'campaign_cmd.c', 'assure_cli.c', 'session_cli.c', 'verify_cmd.c', 'reach_cmd.c')
# the scene description from a config: where the renderer meets the config (with the renderer;
# the render tests build it too)
scenecfg_src = files('scenecfg.c')
# the command line's config loading and a session's header from it (the session tests build
# them too)
sesscli_src = files('cli.c', 'session_cli.c')
# the closed loop written for other tools (the export tests build it too)
archexp_src = files('arch_export.c')
app_args = [
  '-DQT_VERSION="' + meson.project_version() + '"',
  '-DQT_DATA_DIR="' + datadir + '"',
  '-DQT_SOURCE_DIR="' + meson.project_source_root() + '"',
]
app_deps = [config_dep]
