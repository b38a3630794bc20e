#!/usr/bin/env bash
# Debian's SLURM (controller, node daemon, accounting daemon, client tools), MUNGE and MariaDB, for the
# single-node cluster that tests/workflow/test_slurm.py starts (tests/support/slurm_cluster.py). Idempotent: installs only
# what is missing. The packages' own services are not started (policy-rc.d): the test runs its daemons
# itself, on private ports and files, and stops them.
set -euo pipefail

commands=(slurmctld slurmd slurmdbd sbatch sacct sacctmgr munged mariadbd mariadb-install-db)
missing=0
for cmd in "${commands[@]}"; do
    command -v "$cmd" >/dev/null 2>&1 || PATH="$PATH:/usr/sbin" command -v "$cmd" >/dev/null 2>&1 || missing=1
done
if [ "$missing" = 0 ]; then
    exit 0
fi
if [ "$(id -u)" != 0 ]; then
    echo "error: SLURM, MUNGE or MariaDB is missing; as root run: bash tests/support/slurm/setup.sh" >&2
    exit 1
fi

echo "installing SLURM, MUNGE and MariaDB (Debian packages) for the SLURM test"
start=$(date +%s)
policy=/usr/sbin/policy-rc.d
created_policy=0
if [ ! -e "$policy" ]; then
    printf '#!/bin/sh\nexit 101\n' > "$policy"
    chmod +x "$policy"
    created_policy=1
fi
trap '[ "$created_policy" = 1 ] && rm -f "$policy"' EXIT
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends \
    slurmctld slurmd slurmdbd slurm-client munge mariadb-server mariadb-client >/dev/null
echo "installed in $(( $(date +%s) - start )) s"
