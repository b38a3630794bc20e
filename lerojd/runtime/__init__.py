"""Run-time concerns of every command: torch threads, devices, numeric precision, process pools and the
run-folder lock."""
