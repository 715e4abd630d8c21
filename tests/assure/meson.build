test_assure = executable('test_assure', 'test_assure.c',
  include_directories: inc,
  c_args: test_args,
  dependencies: [assure_dep],
)
test('assure', test_assure, suite: 'assure', timeout: 120)

test('campaign_cli', find_program('test_campaign.sh'),
  args: [quadtether.full_path(), meson.project_source_root(), have_nlopt ? 'nlopt' : ''],
  depends: quadtether,
  suite: 'assure',
  timeout: 300,
)
