# the renderer; test_render also drives the quadtether binary, so it depends on it
render_test_args = ['-DQT_SOURCE_DIR="' + meson.project_source_root() + '"']
# Mesa keeps some allocations until exit; LeakSanitizer is told to ignore those only
render_test_env = {
  'QUADTETHER_BIN': quadtether.full_path(),
  'LSAN_OPTIONS': lsan_options,
}

test_render = executable('test_render', 'test_render.c', scenecfg_src,
  include_directories: inc,
  c_args: render_test_args,
  dependencies: [render_dep, config_dep, m_dep],
)
test('render', test_render, env: render_test_env, depends: quadtether, suite: 'render',
  timeout: 300)

test_recorder = executable('test_recorder', 'test_recorder.c', scenecfg_src,
  include_directories: inc,
  c_args: render_test_args,
  dependencies: [render_dep, config_dep, thread_dep, m_dep],
)
test('recorder', test_recorder, env: render_test_env, suite: ['render', 'threads'],
  timeout: 300)

# the label placer: pure geometry, no GL
test_labels = executable('test_labels', 'test_labels.c',
  include_directories: inc,
  dependencies: [render_dep, m_dep],
)
test('labels', test_labels, suite: 'render')

# render --reach (issue 14): the union on the pixel grid, the reach.csv reader, the overlay's
# frames; and the command's refusals of bad enclosure files
test_reach = executable('test_reach', 'test_reach.c', scenecfg_src,
  include_directories: inc,
  c_args: render_test_args,
  dependencies: [render_dep, config_dep, m_dep],
)
test('reach', test_reach, env: render_test_env, suite: 'render', timeout: 120)
test('reach_cli', find_program('test_reach_cli.sh'),
  args: [quadtether.full_path(), meson.project_source_root()],
  env: render_test_env,
  depends: quadtether,
  suite: 'render',
  timeout: 120,
)
