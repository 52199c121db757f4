"""Running one LAMMPS or LIGGGHTS input with -var values, serially on one core."""
import os
import resource
import subprocess

HERE = os.path.dirname(os.path.abspath(__file__))


def children_cpu_seconds():
    """User + system CPU time of all finished child processes so far (run one at a time, so a
    difference around one run is that run's CPU time: robust to other load on a shared machine)."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def run_input(executable, template, variables, run_dir):
    """Runs HERE/template in run_dir; returns (the text of its log, the process's CPU seconds)."""
    log = os.path.join(run_dir, "log.txt")
    command = [executable, "-log", log, "-screen", "none", "-in", os.path.join(HERE, template)]
    if executable == "lmp":
        command.insert(1, "-nocite")
    for name, value in variables.items():
        command += ["-var", name, repr(value) if isinstance(value, float) else str(value)]
    cpu_before = children_cpu_seconds()
    try:
        subprocess.run(command, check=True, cwd=run_dir, env=dict(os.environ, OMP_NUM_THREADS="1"))
    except subprocess.CalledProcessError:
        print(f"{executable} failed; the end of {log}:")
        with open(log) as f:
            print("".join(f.readlines()[-10:]))
        raise
    cpu = children_cpu_seconds() - cpu_before
    with open(log) as f:
        return f.read(), cpu
