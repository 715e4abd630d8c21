# the network evaluator: the vector kernels against the portable ones and against nets worked
# out on paper (suite 'nn'), and its benchmark (meson test --benchmark, or run bench_net)
test_net = executable('test_net', 'test_net.c',
  include_directories: inc,
  dependencies: [nn_eval_dep, nn_blas_dep, thread_dep],
)
test('net', test_net, suite: 'nn', timeout: 60)

bench_net = executable('bench_net', 'bench_net.c',
  include_directories: inc,
  c_args: core_opt + (have_nn ? ['-DQT_HAVE_NN_LOAD=1'] : []),
  dependencies: [have_nn ? nn_load_dep : nn_eval_dep, nn_blas_dep],
)
benchmark('nn_eval', bench_net, timeout: 300,
  args: have_nn ? ['20000', meson.project_source_root() / 'controllers' / 'mlp_bench.onnx'] : [])

if have_nn
  # the loaders: ONNX and .nnet files into a Net (cases written by make_onnx_cases.py)
  test_load = executable('test_load', 'test_load.c',
    include_directories: inc,
    c_args: test_args,
    dependencies: [nn_load_dep],
  )
  test('load', test_load, suite: 'nn', timeout: 120)

  # parity against files made by independent implementations (PyTorch's exporter, the
  # ARCH-COMP benchmark files with numpy references) and the shipped equivalence network
  test_parity = executable('test_parity', 'test_parity.c',
    include_directories: inc,
    c_args: test_args,
    dependencies: [nn_load_dep, nn_blas_dep],
  )
  test('nn_parity', test_parity, suite: 'nn')
endif
