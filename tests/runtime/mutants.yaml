# Mutants of lerojd/runtime/, keyed by the module they change (benchmarks/mutations.py runs them; docs/conventions.md,
# section 11). Each is one bug a refactor could make: `old`, a snippet that occurs exactly once in the module, is
# replaced by `new`; `tests` should then fail; `breaks` names the behaviour it breaks. Adding a mutant is one entry.

lerojd/runtime/code.py:
- name: handoff-digest-of-the-module-names-only
  breaks: an edited module (a post-processing change) still takes the old predictions over
  old: '        h.update(path.read_bytes() + b"\0")'
  new: '        pass'
  tests: ['tests/training/test_handoff.py::test_the_code_digest_covers_every_file_of_the_commands_closure']
- name: closure-skips-module-names-in-strings
  breaks: the detectors the registry loads by name are not part of the training's code
  old: "    out |= set(MODULE_STRING.findall(text))\n"
  new: ''
  tests: [tests/runtime/test_code_identity.py]
- name: closure-misses-parenthesised-imports
  breaks: the names of a `from lerojd.x import (a, b)` spread over lines are not part of the code
  old: import[ \t]+(\([^)]*\)|[^\n#]+)", re.M)
  new: import[ \t]+([^\n#(]+)", re.M)
  tests: [tests/runtime/test_code_identity.py, 'tests/workflow/test_dag.py::test_each_code_digest_covers_every_module_its_jobs_import']
- name: closure-skips-enclosing-packages
  breaks: a package's __init__, run before its modules, is not part of the code
  old: return {".".join(parts[:i]) for i in range(1, len(parts) + 1)}
  new: return {name}
  tests: [tests/runtime/test_code_identity.py]
lerojd/runtime/devices.py:
- name: gpu-slot-lock-shared
  breaks: two processes can hold one GPU slot
  old: fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
  new: fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
  tests: ['tests/workflow/test_faults.py::test_gpu_slots_spread_processes_over_the_gpus_and_free_on_exit']
- name: gpu-pinning-on-one-gpu
  breaks: a single-GPU machine is pinned too
  old: "    if count <= 1:\n        return None"
  new: "    if count < 1:\n        return None"
  tests: ['tests/workflow/test_faults.py::test_gpu_slots_leave_chosen_devices_and_single_gpus_alone']
- name: gpu-slots-from-the-last
  breaks: slots are claimed from the last one
  old: "    for slot in range(slots):\n"
  new: "    for slot in reversed(range(slots)):\n"
  tests: ['tests/workflow/test_faults.py::test_gpu_slots_spread_processes_over_the_gpus_and_free_on_exit']
lerojd/runtime/parallel.py:
- name: map-frames-pool-out-of-order
  breaks: with several workers, results come back in reverse order
  old: 'for result in pool.map(fn, items, chunksize=max(1, len(items) // (8 * workers))):'
  new: 'for result in reversed(list(pool.map(fn, items, chunksize=max(1, len(items) // (8 * workers))))):'
  tests: ['tests/data/test_materialise.py::test_thin_is_deterministic_and_seeded', tests/runtime/test_parallel.py]
- name: map-frames-drops-the-last
  breaks: one worker skips the last frame
  old: "            for item in items:\n"
  new: "            for item in items[:-1]:\n"
  tests: [tests/data/test_materialise.py]
- name: map-frames-workers-capped-by-one
  breaks: two items never run in two processes (the worker count is capped one short)
  old: workers = max(1, min(workers, os.cpu_count() or 1, len(items) or 1))
  new: workers = max(1, min(workers, os.cpu_count() or 1, len(items) - 1))
  tests: [tests/runtime/test_parallel.py]
lerojd/runtime/precision.py:
- name: bf16-needs-every-flag
  breaks: auto needs both AMX-BF16 and AVX-512 BF16
  old: any(f in cpu_flags() for f in CPU_BF16_FLAGS)
  new: all(f in cpu_flags() for f in CPU_BF16_FLAGS)
  tests: ['tests/runtime/test_precision.py::test_auto_picks_bf16_only_where_the_cpu_has_bf16_units']
- name: auto-inverted
  breaks: auto picks bf16 where it is slow
  old: return "bf16" if fast_bf16(device) else "fp32"
  new: return "fp32" if fast_bf16(device) else "bf16"
  tests: ['tests/runtime/test_precision.py::test_auto_picks_bf16_only_where_the_cpu_has_bf16_units']
- name: autocast-in-float16
  breaks: bf16 runs autocast in float16
  old: torch.autocast(device.type, dtype=torch.bfloat16)
  new: torch.autocast(device.type, dtype=torch.float16)
  tests: ['tests/runtime/test_precision.py::test_bf16_forward_gives_float32_head_maps_close_to_fp32', tests/ops/test_sparse_conv.py]
lerojd/runtime/runlock.py:
- name: runlock-shared-lock
  breaks: 'two writers share a run folder: the lock is shared, not exclusive'
  old: fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
  new: fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
  tests: [tests/runtime/test_runlock.py]
- name: runlock-stale-inode-kept
  breaks: a lock won on a lock file its holder removed counts, though a third process locks the new file
  old: 'if os.fstat(fd).st_ino == os.stat(path).st_ino:'
  new: 'if True:'
  tests: [tests/runtime/test_runlock.py]
- name: runlock-output-folder-not-the-run
  breaks: lerojd predict locks <run>/predictions, not the run folder the training writes
  old: "        if output.is_relative_to(run):\n            return run\n"
  new: ''
  tests: [tests/runtime/test_runlock.py]
lerojd/runtime/threads.py:
- name: thread-count-not-restored
  breaks: one_torch_thread leaves torch at one thread
  old: "        torch.set_num_threads(threads)\n"
  new: "        pass\n"
  tests: [tests/runtime/test_parallel.py]
- name: thread-count-restored-to-one
  breaks: 'the count is read after it was set: the block ends at one thread'
  old: "    threads = torch.get_num_threads()\n    torch.set_num_threads(1)"
  new: "    torch.set_num_threads(1)\n    threads = torch.get_num_threads()"
  tests: [tests/runtime/test_parallel.py]
- name: thread-count-restored-only-on-success
  breaks: an exception in the block leaves torch at one thread
  old: "    try:\n        yield\n    finally:\n        torch.set_num_threads(threads)"
  new: "    yield\n    torch.set_num_threads(threads)"
  tests: [tests/runtime/test_parallel.py]
