# the network loaders: ONNX and .nnet files into a Net (cases written by make_onnx_cases.py)
if have_nn
  test_load = executable('test_load', 'test_load.c',
    include_directories: inc,
    c_args: test_args,
    dependencies: [nn_load_dep],
  )
  test('load', test_load, suite: 'nn', timeout: 120)
endif
