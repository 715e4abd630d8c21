project('quadtether', 'c',
  version: '0.1.0',
  license: 'MIT',
  meson_version: '>=1.0.0',
  default_options: [
    'c_std=c11',
    'warning_level=3',
    'buildtype=debugoptimized',
    'b_ndebug=false',
    'b_lto=true',
  ],
)

cc = meson.get_compiler('c')

add_project_arguments('-D_POSIX_C_SOURCE=200809L', language: 'c')
add_project_arguments(cc.get_supported_arguments([
  '-Wshadow',
  '-Wstrict-prototypes',
  '-Wmissing-prototypes',
  '-Wpointer-arith',
  '-Wformat=2',
  '-Wvla',
  '-Wundef',
  '-Wwrite-strings',
  '-Wnull-dereference',
  '-Wimplicit-fallthrough',
  '-Werror=implicit-function-declaration',
  '-Werror=return-type',
  '-Werror=incompatible-pointer-types',
  '-Werror=int-conversion',
]), language: 'c')

m_dep = cc.find_library('m', required: false)
yaml_dep = dependency('yaml-0.1')
thread_dep = dependency('threads')
ncurses_dep = dependency('ncursesw', required: get_option('dashboard'))

inc = include_directories('src')

# data files (shaders, font) are found here when installed
datadir = get_option('prefix') / get_option('datadir') / meson.project_name()

# the step is 10 % fewer instructions at -O3 than at -O2 (callgrind, BENCHMARKS.md); -O3 only
# where the build optimises anyway, so a debug build (-O0, -Og) stays debuggable
core_opt = get_option('optimization') in ['2', '3'] ? ['-O3'] : []

subdir('src/nn')
subdir('src/core')
subdir('src/io')
subdir('src/config')
subdir('src/sim')
subdir('src/session')
subdir('src/assure')
subdir('src/verify')
subdir('src/reach')
if ncurses_dep.found()
  subdir('src/dash')
endif
subdir('src/app')
app_deps += io_dep
app_deps += session_dep
app_deps += assure_dep
app_deps += verify_dep
app_deps += reach_dep
if have_nlopt
  app_src += files('src/app/falsify_cmd.c')
  app_args += '-DQT_HAVE_NLOPT=1'
endif
# export reads and writes network files
if have_nn
  app_src += files('src/app/export_cmd.c') + archexp_src
  app_args += '-DQT_HAVE_NN=1'
endif
if ncurses_dep.found()
  app_deps += dash_dep
  app_args += '-DQT_HAVE_DASH=1'
endif

# the headless renderer (issue 4): OSMesa for GL on the CPU, libpng for the frames
osmesa_dep = dependency('osmesa', required: get_option('render'))
png_dep = dependency('libpng', required: get_option('render'))
have_render = osmesa_dep.found() and png_dep.found()
if have_render
  subdir('src/render')
  app_src += files('src/app/render_cmd.c') + scenecfg_src
  app_deps += render_dep
  app_args += '-DQT_HAVE_RENDER=1'
endif

# the program sits at the top of the build folder: ./build/quadtether
quadtether = executable('quadtether', app_src,
  include_directories: inc,
  c_args: app_args,
  dependencies: app_deps,
  install: true,
)

install_subdir('scenarios', install_dir: datadir)

# the Python package (python/quadtether) over libquadtether (src/api): build/python is
# importable; an interpreter with numpy (Debian's), not whichever python3 is first on PATH
py = import('python').find_installation(modules: ['numpy'],
  required: get_option('python'))
have_python = py.found()
if have_python
  py_pkg_dir = py.get_install_dir() / 'quadtether'
  subdir('src/api')
  subdir('python/quadtether')
endif

subdir('tests')

summary({
  'dashboard': ncurses_dep.found(),
  'render': have_render,
  'python': have_python,
  'nlopt': have_nlopt,
  'mpfi': have_mpfi,
}, section: 'features')
