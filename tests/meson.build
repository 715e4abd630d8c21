# one executable per suite; QT_SOURCE_DIR lets them find the shipped config.yaml
test_args = ['-DQT_SOURCE_DIR="' + meson.project_source_root() + '"']

# OSMesa's own process-lifetime allocations, kept out of LeakSanitizer's reports
lsan_options = 'suppressions=' + (meson.current_source_dir() / 'lsan.supp') + ':print_suppressions=0'

core_suites = {
  'events': [core_dep],
  'dynamics': [config_dep],
  'pid': [core_dep],
  'control': [config_dep],
  'config': [config_dep],
  'world': [core_dep],
  'scenarios': [config_dep],
  'outputs': [config_dep],
  'network': [config_dep],
}
foreach name, deps : core_suites
  exe = executable('test_' + name, 'test_' + name + '.c',
    include_directories: inc,
    c_args: test_args,
    dependencies: deps,
  )
  test(name, exe, suite: 'core', timeout: 120)
endforeach

# the module walls: every #include against the table in check_includes.sh
test('check_includes', find_program('check_includes.sh'),
  args: [meson.project_source_root() / 'src'],
  suite: 'core',
)

test('cli', find_program('test_cli.sh'),
  args: [quadtether.full_path(), meson.project_source_root()],
  depends: quadtether,
  suite: 'core',
  timeout: 120,
)

test('outputs_cli', find_program('test_outputs.sh'),
  args: [quadtether.full_path(), meson.project_source_root(), have_render ? 'render' : ''],
  env: {'LSAN_OPTIONS': lsan_options},
  depends: quadtether,
  suite: 'core',
  timeout: 120,
)

subdir('sim')

# networks: the loaders and the evaluator against independent references
subdir('nn')

# fuzz harnesses: the corpus replay, and the libFuzzer builds with -Dfuzz=enabled
subdir('fuzz')

if ncurses_dep.found()
  subdir('dash')
endif

if have_render
  subdir('render')
endif

# safety assurance: statistics, sampling, campaigns and their command line
subdir('assure')
