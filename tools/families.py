#!/usr/bin/env python3
"""Writes the scenario families of the mover campaign (issue 15) from the one table below:
config/sim_worlds/families/<family>.yaml, config/missions/families/<family>.yaml and
config/bench/campaign.yaml. Each world is a sparse forest along the route (0, 0, 2) -> (50, 0, 2)
plus seeded `encounters:` (plugins/drone_sim/README.md): the flight's seed draws the meeting
points, speeds, timing, headings and offsets, so one file is a family of scenarios.

  tools/families.py            # rewrite the files (they are committed; rerun after editing)
"""
import os

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
ROUTE = "{from: [0, 0, 2], to: [50, 0, 2]}"
BALL = "{type: sphere, radius: 0.4}"
WALKER = "{type: cylinder, radius: 0.25, height: 1.8}"
POLE = "{type: cylinder, radius: 0.3, height: 4}"

# family -> (what it is, encounters: list of dicts of keys written as given, extra world text)
FAMILIES = {
    "crossing_30": ("a mover crossing the route at 30° (nearly along it)", [dict(family="crossing", angle_deg="[25, 35]")], ""),
    "crossing_60": ("a mover crossing at 60°", [dict(family="crossing", angle_deg="[55, 65]")], ""),
    "crossing_90": ("a mover crossing at right angles", [dict(family="crossing", angle_deg="[85, 95]")], ""),
    "crossing_120": ("a mover crossing at 120° (against the vehicle)", [dict(family="crossing", angle_deg="[115, 125]")], ""),
    "crossing_150": ("a mover crossing at 150° (nearly head-on)", [dict(family="crossing", angle_deg="[145, 155]")], ""),
    "head_on": ("a mover coming down the route", [dict(family="head_on", lateral_m="[-0.5, 0.5]")], ""),
    "fast_head_on": ("a mover coming down the route at up to 2x the vehicle's speed", [dict(family="head_on", speed_mps="[1.5, 3.0]")], ""),
    "overtaking": ("a faster mover overtaking from behind", [dict(family="overtaking", speed_mps="[2.0, 3.0]", lateral_m="[-0.6, 0.6]")], ""),
    "fast_crossing": ("a crossing mover at up to 2x the vehicle's speed", [dict(family="crossing", angle_deg="[70, 110]", speed_mps="[1.5, 3.0]")], ""),
    "group": ("a group of 3-6 movers crossing together", [dict(family="crossing", angle_deg="[80, 100]", count="[3, 6]", spacing_m="[1.2, 2.5]", timing_s="[-1.5, 1.5]")], ""),
    "circling": ("a pole circling across the route", [dict(family="circling", radius_m="[1.5, 3.0]", lateral_m="[-1, 1]", speed_mps="[0.6, 1.2]", shape=POLE)], ""),
    "zigzag": ("a mover zig-zagging across the route towards the vehicle", [dict(family="zigzag", radius_m="[2, 3]", spacing_m="[2, 3]", speed_mps="[0.8, 1.5]")], ""),
    "walkers": ("walkers at ground level crossing among the trunks", [dict(family="crossing", angle_deg="[60, 120]", count="[2, 3]", spacing_m="[3, 6]", speed_mps="[0.8, 1.4]", z_m="0.9", shape=WALKER)], ""),
    "occluded": ("a mover stepping out from behind a wide trunk beside the route", [dict(family="occluded", angle_deg="[75, 105]", timing_s="[-0.5, 0.5]")], ""),
    # The mover's line runs 20 m either way of the meeting point, past both ends of the 20 m
    # walls, so it leaves the corridor. (Shard 1 flew span 16: the mover bounced inside the
    # corridor for the whole flight, and passing needed the moment it was at the far end.)
    "corridor": ("a 3 m corridor between walls, shared with a mover coming down it",
                 [dict(family="head_on", at_m="[25, 30]", lateral_m="[-0.4, 0.4]", speed_mps="[0.6, 1.2]", span_m="40")],
                 "obstacles:\n  - {type: box, center: [27, 1.75, 3], size: [20, 0.5, 6]}\n  - {type: box, center: [27, -1.75, 3], size: [20, 0.5, 6]}\n"),
    "mixed": ("a crossing mover, a circling pole and an overtaker", [dict(family="crossing", at_m="[12, 20]"), dict(family="circling", at_m="[28, 34]", shape=POLE), dict(family="overtaking", at_m="[38, 44]", speed_mps="[2, 2.5]")], ""),
    "two_groups": ("two crossing groups from both sides", [dict(family="crossing", at_m="[12, 20]", count="[2, 4]"), dict(family="crossing", at_m="[30, 38]", count="[2, 4]")], ""),
    "late_crossing": ("a crossing mover timed to arrive just after the vehicle", [dict(family="crossing", angle_deg="[80, 100]", timing_s="[0.5, 2.0]")], ""),
}
# Existing missions that join the campaign so regressions there show up too.
EXISTING = ["forest", "long_range"]

FOREST = """forests:
  - area: {{min: [4, -12], max: [46, 12]}}
    density_per_m2: {density}
    trunk_radius_m: [0.1, 0.3]
    height_m: [4, 9]
    min_gap_m: 1.2
    keep_out: [{{center: [0, 0], radius_m: 2.5}}, {{center: [50, 0], radius_m: 2.5}}{keep}]
"""


def yaml_map(d):
    return "{" + ", ".join(f"{k}: {v}" for k, v in d.items()) + "}"


def world(name, what, encounters, extra):
    keep = ""
    if name == "corridor":
        keep = ", {center: [20, 0], radius_m: 3}, {center: [27, 0], radius_m: 3}, {center: [34, 0], radius_m: 3}"
    text = f"# Scenario family {name}: {what}. Written by tools/families.py; seeded by the flight.\n"
    text += "bounds: {min: [-5, -15, 0], max: [55, 15, 12]}\nground: true\n"
    text += FOREST.format(density=0.05, keep=keep)
    text += extra
    text += "encounters:\n"
    for e in encounters:
        e = dict(e)
        e.setdefault("route", ROUTE)
        e.setdefault("shape", BALL)
        text += "  - " + yaml_map(e) + "\n"
    return text


def mission(name, what, motion=True, base_file="forest_moving.yaml", world=None):
    """forest_moving.yaml's settings on the family's world; motion=False: the paper's policy."""
    base = open(os.path.join(ROOT, "config/missions", base_file)).read()
    world = world or f"../../sim_worlds/families/{name}.yaml"
    policy = "" if motion else " With motion off: the paper's policy, every obstacle static."
    out = [f"# Scenario family {name}: {what}.{policy} Written by tools/families.py."]
    for line in base.splitlines()[1:]:
        if line.startswith("name:"):
            line = f"name: {name}" + ("" if motion else "_motion_off")
        line = line.replace(f"../sim_worlds/{base_file}", world)
        line = line.replace("perception: ../perception.yaml", "perception: ../../perception.yaml")
        if line.startswith("motion:") and not motion:
            line = "motion: {enabled: false}                # the paper: every obstacle static"
        out.append(line)
    if not motion and not any(l.startswith("motion:") for l in out):
        out.append("motion: {enabled: false}                # the paper: every obstacle static")
    return "\n".join(out) + "\n"


def bench(name, missions, what, lock_step=False):
    timing = ("lock_step: true   # replayable flights on simulated time, as fast as the machine allows: the\n"
              "                  # safety figures (latencies only mean something in the real-time campaign)\n"
              if lock_step else
              "speed: 2          # 2x real time (planner time costs 2x simulated time: pessimistic)\n")
    jobs = 2 if lock_step else 1
    return f"""# {what}: {len(missions)} families x 50 seeds = {50 * len(missions)} flights.
# Written by tools/families.py. Shard it: --shard i/N (or --slurm N), then `mavplan bench merge`.
#   build/bin/mavplan bench config/bench/{name}.yaml --out runs/{name} --jobs {jobs}
name: {name}
kind: mission
missions:
""" + "".join(f"  - ../missions/{m}\n" for m in missions) + """seeds: {first: 0, count: 50}
""" + timing + """timeout_s: 600
"""


def main():
    os.makedirs(os.path.join(ROOT, "config/missions/families/motion_off"), exist_ok=True)
    for name, (what, encounters, extra) in FAMILIES.items():
        with open(os.path.join(ROOT, f"config/sim_worlds/families/{name}.yaml"), "w") as f:
            f.write(world(name, what, encounters, extra))
        with open(os.path.join(ROOT, f"config/missions/families/{name}.yaml"), "w") as f:
            f.write(mission(name, what))
        with open(os.path.join(ROOT, f"config/missions/families/motion_off/{name}.yaml"), "w") as f:
            f.write(mission(name, what, motion=False, world=f"../../../sim_worlds/families/{name}.yaml").replace(
                "../../perception.yaml", "../../../perception.yaml"))
    for name in EXISTING:  # their motion-off twins, on their own worlds
        what = f"the existing {name} mission"
        with open(os.path.join(ROOT, f"config/missions/families/motion_off/{name}.yaml"), "w") as f:
            f.write(mission(name, what, motion=False, base_file=f"{name}.yaml",
                            world=f"../../../sim_worlds/{name}.yaml").replace("../../perception.yaml",
                                                                                "../../../perception.yaml"))
    missions = [f"families/{n}.yaml" for n in FAMILIES] + [f"{n}.yaml" for n in EXISTING]
    off = [f"families/motion_off/{n}.yaml" for n in list(FAMILIES) + EXISTING]
    with open(os.path.join(ROOT, "config/bench/campaign.yaml"), "w") as f:
        f.write(bench("campaign", missions, "The mover campaign (issue 15)"))
    with open(os.path.join(ROOT, "config/bench/campaign_motion_off.yaml"), "w") as f:
        f.write(bench("campaign_motion_off", off, "The same campaign with motion off (the paper's policy)"))
    with open(os.path.join(ROOT, "config/bench/campaign_lock_step.yaml"), "w") as f:
        f.write(bench("campaign_lock_step", missions, "The mover campaign in lock-step (replayable)", True))
    with open(os.path.join(ROOT, "config/bench/campaign_motion_off_lock_step.yaml"), "w") as f:
        f.write(bench("campaign_motion_off_lock_step", off, "The motion-off campaign in lock-step (replayable)", True))
    print(f"{len(FAMILIES)} families written, campaigns of {50 * len(missions)} flights (motion on and off)")


if __name__ == "__main__":
    main()
