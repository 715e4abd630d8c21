# the fuzz harnesses: a replay of the committed corpus in every build (any compiler), and
# with -Dfuzz=enabled the libFuzzer executables, built with clang
fuzz_targets = ['config', 'inputs', 'saver']
config_src = files('../../src/config/config.c', '../../src/config/inputs.c',
  '../../src/config/util.c')

foreach t : fuzz_targets
  exe = executable('replay_' + t, 'fuzz_' + t + '.c', 'fuzz_common.c', 'replay.c',
    include_directories: inc,
    dependencies: config_dep,
  )
  test('fuzz_replay_' + t, exe,
    args: [meson.current_source_dir() / 'corpus' / t],
    suite: 'core',
    timeout: 60,
  )
endforeach

fuzz_opt = get_option('fuzz')
if fuzz_opt.enabled() and cc.get_id() != 'clang'
  error('-Dfuzz=enabled needs clang (libFuzzer), but the C compiler is ' + cc.get_id() +
        ': set up a separate build with CC=clang meson setup build-fuzz -Dfuzz=enabled')
endif
if fuzz_opt.allowed() and cc.get_id() == 'clang'
  # the loader itself is compiled in, so libFuzzer sees its coverage
  fuzz_flags = ['-fsanitize=fuzzer,address,undefined', '-fno-sanitize-recover=undefined']
  foreach t : fuzz_targets
    executable('fuzz_' + t, 'fuzz_' + t + '.c', 'fuzz_common.c', config_src,
      include_directories: inc,
      c_args: fuzz_flags,
      link_args: fuzz_flags,
      dependencies: [core_dep, io_dep, yaml_dep, m_dep],
    )
  endforeach
endif
