# network verification (verify-net): certified output bounds over a box of inputs, the split
# search across threads, the property and its VNN-LIB text. Pure computation: no files.
verify_lib = static_library('qtverify', 'property.c', 'bounds.c', 'verify.c', 'vnnlib.c',
  include_directories: inc,
  c_args: cc.get_supported_arguments(['-fno-math-errno'] + core_opt),
  dependencies: [core_dep, thread_dep, m_dep],
)
verify_dep = declare_dependency(link_with: verify_lib, include_directories: inc,
  dependencies: [core_dep, thread_dep, m_dep])
