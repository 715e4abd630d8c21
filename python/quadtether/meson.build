# build/python/quadtether: the package's files and the library beside them, so
# PYTHONPATH=build/python imports it; meson install puts both in the interpreter's site folder
py_sources = files('__init__.py', '_lib.py', 'env.py', 'spaces.py', 'vec.py', 'expert.py')
foreach f : py_sources
  configure_file(input: f, output: '@PLAINNAME@', copy: true)
endforeach
py.install_sources(py_sources, subdir: 'quadtether')
py_lib_copy = custom_target('quadtether-lib',
  input: api_lib,
  output: 'libquadtether.so',
  command: ['cp', '@INPUT@', '@OUTPUT@'],
  build_by_default: true,
)
