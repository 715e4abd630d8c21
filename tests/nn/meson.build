# networks: parity against files made by independent implementations (PyTorch's exporter, the
# ARCH-COMP benchmark files with numpy references) and the shipped equivalence network
if is_variable('nn_load_dep')
  test_parity = executable('test_parity', 'test_parity.c',
    include_directories: inc,
    c_args: test_args,
    dependencies: [nn_load_dep],
  )
  test('nn_parity', test_parity, suite: 'nn')
endif
