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
  'simbatch': [config_dep, dependency('threads')],
  'shield': [config_dep],
}
foreach name, deps : core_suites
  exe = executable('test_' + name, 'test_' + name + '.c',
    include_directories: inc,
    c_args: test_args,
    dependencies: deps,
  )
  test(name, exe, suite: 'core', timeout: 120)
endforeach
# the model's trig: every width of SLEEF's gives the same bits
test('qtmath', executable('test_qtmath', 'test_qtmath.c',
    include_directories: inc,
    c_args: test_args + (sleef_dep.found() ? ['-DQT_HAVE_SLEEF=1'] : []),
    dependencies: [core_dep],
  ),
  suite: 'core',
)
# the batch's parts on threads at once (the case alone, for the threads suite under TSan)
test('simbatch_threads', executable('test_simbatch_threads', 'test_simbatch.c',
    include_directories: inc,
    c_args: test_args,
    dependencies: [config_dep, dependency('threads')],
  ),
  args: ['threads_match'],
  suite: ['core', 'threads'],
)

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

# quadtether export --format arch (issue 13): the exported equations against the C model, the
# .nnet writer, and the command line
if have_nn
  test('export', executable('test_export', ['test_export.c'] + archexp_src,
      include_directories: inc,
      c_args: test_args,
      dependencies: [config_dep],
    ),
    suite: 'core',
  )
  # the dynamics.c the export writes for relu_act, plain and with drag and rope damping (the
  # sets the test lays over its own config), each compiled into a test of its own
  export_drag_sets = ['disturbances.drag.quad_linear=0.1', 'disturbances.drag.quad_quadratic=0.03',
    'disturbances.drag.payload_linear=0.2', 'disturbances.drag.payload_quadratic=0.05',
    'disturbances.rope_damping=0.1']
  foreach variant : ['plain', 'drag']
    sets = ''
    if variant == 'drag'
      foreach a : export_drag_sets
        sets += ' --set ' + a
      endforeach
    endif
    dyn_c = custom_target('export_relu_act_' + variant + '_dynamics.c',
      output: 'export_relu_act_' + variant + '_dynamics.c',
      command: [find_program('sh'), '-c',
        '"$1" export --format arch --config "$2/config.yaml" --scenario "$2/controllers/relu_act.yaml"' + sets + ' --out "$3.d" >/dev/null && cp "$3.d/dynamics.c" "$3"',
        'sh', quadtether, meson.project_source_root(), '@OUTPUT@'],
      depend_files: files('../controllers/relu_act.yaml', '../controllers/relu_act.onnx'),
    )
    test('export_c_' + variant, executable('test_export_c_' + variant, ['test_export_c.c', dyn_c],
        include_directories: inc,
        c_args: test_args + (variant == 'drag' ? ['-DEXPORT_SETS="' + ','.join(export_drag_sets) + '"'] : []),
        dependencies: [config_dep],
      ),
      suite: 'core',
    )
  endforeach
  test('export_cli', find_program('test_export.sh'),
    args: [quadtether.full_path(), meson.project_source_root()],
    depends: quadtether,
    suite: 'core',
    timeout: 120,
  )
endif

subdir('sim')
subdir('session')

# networks: the loaders and the evaluator against independent references
subdir('nn')

# verify-net: certified bounds, its search, the property and VNN-LIB
subdir('verify')

# the reachability's interval arithmetic against MPFR and MPFI at 200 bits
subdir('reach')

# fuzz harnesses: the corpus replay, and the libFuzzer builds with -Dfuzz=enabled
subdir('fuzz')

if ncurses_dep.found()
  subdir('dash')
endif

if have_render
  subdir('render')
endif

# the Python package (python/quadtether) with pytest, over build/python. A sanitizer-built
# library cannot be loaded into an uninstrumented Python (ASan aborts): those builds skip it.
if have_python
  # the C API itself, in every build (sanitizers included)
  test('api', executable('test_api', 'test_api.c',
      include_directories: inc,
      c_args: test_args,
      link_with: api_lib,
    ),
    suite: ['core', 'threads'],
  )
  py_env = {
    'PYTHONPATH': meson.project_build_root() / 'python',
    'PYTHONDONTWRITEBYTECODE': '1',
    'QUADTETHER': quadtether.full_path(),
    'QT_SOURCE': meson.project_source_root(),
  }
  if get_option('b_sanitize') != 'none'
    test('python', py, args: ['-c', 'import sys; print("sanitizer build: the Python suite is skipped"); sys.exit(77)'],
      suite: 'python')
  elif run_command(py, '-c', 'import pytest', check: false).returncode() != 0
    test('python', py, args: ['-c', 'import sys; print("no pytest (python3-pytest): skipped"); sys.exit(77)'],
      suite: 'python')
  else
    test('python', py,
      args: ['-m', 'pytest', '-q', '-p', 'no:cacheprovider', meson.current_source_dir() / 'python'],
      env: py_env,
      depends: [quadtether, py_lib_copy],
      suite: 'python',
      timeout: 120,
    )
    # examples/train_bc.py in its reduced setting (a small network, a few epochs): it clones,
    # exports ONNX and flies the file through the CLI; with torch and onnx only
    if run_command(py, '-c', 'import torch, onnx', check: false).returncode() == 0
      test('train_bc_quick', py,
        args: [meson.project_source_root() / 'examples' / 'train_bc.py', '--quick',
               '--out', meson.current_build_dir() / 'bc_quick.onnx'],
        env: py_env,
        depends: [quadtether, py_lib_copy],
        suite: 'python',
        timeout: 120,
      )
    endif
  endif
endif
# safety assurance: statistics, sampling, campaigns and their command line
subdir('assure')
