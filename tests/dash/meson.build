# the live dashboard: the text and screens without a terminal, and the real binary driven
# through tmux (the channel it reads is tested in tests/sim)

test_text = executable('test_dash_text', 'test_text.c',
  include_directories: inc,
  dependencies: [dash_dep, config_dep],
)
test('dash_text', test_text, suite: 'dash',
  env: ['QT_CONFIG_YAML=' + (meson.project_source_root() / 'config.yaml')],
)

sh = find_program('sh')
test('dash_tmux', sh,
  args: [files('tmux_e2e.sh'), quadtether, meson.project_source_root() / 'config.yaml'],
  suite: 'dash',
  env: ['LSAN_OPTIONS=' + lsan_options], # recording frames makes an OSMesa context
  timeout: 60,
  is_parallel: false,
)

# live sessions recorded in tmux and replayed by run, render and live (issue 15)
test('session_tmux', sh,
  args: [files('session_e2e.sh'), quadtether, meson.project_source_root() / 'config.yaml'],
  suite: 'dash',
  env: ['LSAN_OPTIONS=' + lsan_options],
  timeout: 120,
  is_parallel: false,
)
