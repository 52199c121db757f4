"""The benchmark scene as a millkin dem-impact spec, and one run of it.

The spec follows the DEM engine's scene schema (api/schemas/dem-impact.schema.json on branch dem):
the bed comes from the shared bed file, the ball's exact initial state is given, and the run is
exactly IMPACT_STEPS steps of DT. Contact events are off, as the peers record none.
"""
import json
import os
import subprocess

import peer_run
import scene

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
MILLKIN_RUN = os.environ.get("MILLKIN_RUN", os.path.join(REPO, "build", "engine", "millkin-run"))


def material(m):
    return {"youngs_modulus": m["E"], "poisson_ratio": m["nu"], "density": m["rho"]}


def impact_spec(bed_path, ball_position, record_events=False, steps=scene.IMPACT_STEPS, box=scene.BOX_XY,
                ball_speed=scene.IMPACT_SPEED, history_every=scene.HISTORY_EVERY):
    return {
        "description": "millkin peer benchmark (bench/peers): ball impact on the shared settled bed",
        "materials": {"glass": material(scene.GLASS), "steel": material(scene.STEEL)},
        "interaction_default": {"restitution": scene.RESTITUTION, "friction": scene.FRICTION},
        "classes": [{"diameter": scene.PARTICLE_DIAMETER, "material": "glass", "mass_fraction": 1.0}],
        "bed": {"size": [box, box], "boundaries": "periodic",
                "from_file": os.path.abspath(bed_path), "plate_material": "glass"},
        "ball": {"diameter": scene.BALL_DIAMETER, "material": "steel",
                 "position": list(ball_position), "velocity": [0.0, 0.0, -ball_speed]},
        "gravity": scene.GRAVITY,
        "time_step": {"dt": scene.DT},
        "end": {"max_steps": steps, "at_rest": False},
        "neighbor": {"skin": scene.NEIGHBOR_SKIN / scene.PARTICLE_DIAMETER},
        "record": {"events": record_events, "aggregates": record_events, "event_table": False,
                   "history_every": history_every},
    }


def run(bed_path, run_dir, ball_position, record_events=False, steps=scene.IMPACT_STEPS, binary=None, **spec_options):
    """spec_options: impact_spec's box, ball_speed, history_every."""
    spec_path = os.path.join(run_dir, "scene.json")
    with open(spec_path, "w") as f:
        json.dump(impact_spec(bed_path, ball_position, record_events, steps, **spec_options), f, indent=2)
    cpu_before = peer_run.children_cpu_seconds()
    with open(os.path.join(run_dir, "stderr.txt"), "w") as err:
        done = subprocess.run([binary or MILLKIN_RUN, "dem-impact", spec_path, "--json", "-"], check=True, stdout=subprocess.PIPE,
                              stderr=err, text=True, env=dict(os.environ, OMP_NUM_THREADS="1"))
    cpu = peer_run.children_cpu_seconds() - cpu_before
    with open(os.path.join(run_dir, "summary.json"), "w") as f:
        f.write(done.stdout)
    summary = json.loads(done.stdout)
    perf, history = summary["performance"], summary["history"]
    if perf["threads"] != 1:
        raise RuntimeError(f"millkin ran on {perf['threads']} threads; the benchmark is per core")
    return {"wall_s": perf["wall_s"], "cpu_s": cpu, "steps": perf["steps"], "particles": perf["particles"],
            "threads": 1,
            "history": {"t": history["t"], "ke": history["ke"], "ball_z": history["ball_z"],
                        "ball_vz": history["ball_vz"]}}
