# the network evaluator: pure, and allocation-free once a Net is set up; libm, and SLEEF's
# vector tanh and exp for the AVX2 kernels when it is there
sleef_dep = dependency('sleef', required: get_option('sleef'))
nn_eval_args = cc.get_supported_arguments(['-fno-math-errno'] + core_opt)
if sleef_dep.found()
  nn_eval_args += '-DQT_HAVE_SLEEF=1'
endif
nn_eval_lib = static_library('qtnneval', 'net.c', 'kernels.c',
  include_directories: inc,
  c_args: nn_eval_args,
  dependencies: [m_dep, sleef_dep],
)
nn_eval_dep = declare_dependency(link_with: nn_eval_lib, include_directories: inc,
  dependencies: [m_dep, sleef_dep])

# the batch evaluator through OpenBLAS (blas.h): its own library, linked by the benchmark and
# the tests only, since loading OpenBLAS starts its thread pool in the program
blas_dep = dependency('openblas', required: false)
if not blas_dep.found() and not get_option('blas').disabled()
  blas_dep = cc.find_library('openblas', required: get_option('blas'), has_headers: ['cblas.h'])
endif
have_blas = not get_option('blas').disabled() and blas_dep.found()
if have_blas
  nn_blas_lib = static_library('qtnnblas', 'blas.c',
    include_directories: inc,
    dependencies: [nn_eval_dep, blas_dep, thread_dep],
  )
  nn_blas_dep = declare_dependency(link_with: nn_blas_lib, include_directories: inc,
    compile_args: '-DQT_HAVE_BLAS=1', dependencies: [nn_eval_dep, blas_dep, thread_dep])
else
  nn_blas_dep = nn_eval_dep
endif
summary({'blas (OpenBLAS batch evaluator)': have_blas}, section: 'features')

# the loaders (load.h): ONNX through protobuf-c, its C code generated here from the onnx.proto
# Debian ships (libonnx-dev); .nnet text; the SHA-256 of a file by nettle. All or nothing:
# without any of them the loader library is not built (have_nn false).
fs = import('fs')
protoc_c = find_program('protoc-c', required: get_option('nn'))
protobuf_c_dep = dependency('libprotobuf-c', required: get_option('nn'))
nettle_dep = dependency('nettle', required: get_option('nn'))
onnx_proto_dir = ''
foreach d : ['/usr/include/onnx', '/usr/local/include/onnx']
  if onnx_proto_dir == '' and fs.is_file(d / 'onnx.proto')
    onnx_proto_dir = d
  endif
endforeach
if onnx_proto_dir == '' and get_option('nn').enabled()
  error('-Dnn=enabled: onnx.proto not found in /usr/include/onnx (install libonnx-dev)')
endif
have_nn = (not get_option('nn').disabled() and protoc_c.found() and protobuf_c_dep.found()
           and nettle_dep.found() and onnx_proto_dir != '')
if have_nn
  onnx_pb = custom_target('onnx.pb-c',
    input: onnx_proto_dir / 'onnx.proto',
    output: ['onnx.pb-c.c', 'onnx.pb-c.h'],
    command: [protoc_c, '--proto_path=' + onnx_proto_dir, '--c_out=@OUTDIR@', '@INPUT@'],
  )
  # generated code: not held to the project's warnings
  onnx_pb_lib = static_library('qtonnxpb', onnx_pb,
    c_args: ['-w'],
    override_options: ['werror=false', 'warning_level=0'],
    dependencies: protobuf_c_dep,
  )
  nn_load_lib = static_library('qtnnload', 'load.c', 'onnx.c', 'nnet.c', onnx_pb[1],
    include_directories: inc,
    c_args: ['-DQT_NN_ONNX=1'],
    link_with: onnx_pb_lib,
    dependencies: [nn_eval_dep, protobuf_c_dep, nettle_dep, m_dep],
  )
  nn_load_dep = declare_dependency(link_with: nn_load_lib, include_directories: inc,
    dependencies: [nn_eval_dep, protobuf_c_dep, nettle_dep])
endif
summary({'nn (ONNX and .nnet files)': have_nn}, section: 'features')
