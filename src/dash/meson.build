# the live terminal UI: the only includer of curses (term.c); the rest is plain C and tested
# without a terminal. It sees the channel and the snapshot (sim), core's plain types and the
# settings header of config, never the Sim or the config module: the app hands it a DashSetup
dash_lib = static_library('qtdash',
  'grid.c', 'fmt.c', 'canvas.c', 'layout.c', 'ui.c', 'view.c', 'term.c', 'dash.c',
  include_directories: inc,
  dependencies: [sim_dep, ncurses_dep, m_dep],
)
dash_dep = declare_dependency(link_with: dash_lib,
  dependencies: [sim_dep, ncurses_dep, m_dep])
