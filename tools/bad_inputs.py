#!/usr/bin/python3
"""bad_inputs.py: a hostile-user campaign against the mavplan CLI.

Usage:
  tools/bad_inputs.py [--mavplan PATH] [--out DIR] [--jobs N] [--timeout S]
                      [--shard I/N] [--only CLASS] [--list]

  --mavplan PATH  the binary under test (default build/bin/mavplan, relative to the source tree);
                  its plugins are the ones found relative to it (PATH/../../lib/mavplan/plugins)
  --out DIR       where the cases and the report go (default /tmp/bad_inputs)
  --jobs N        cases run in parallel (default 2)
  --timeout S     wall seconds per case before its process group is killed (default 60;
                  cases whose input is a FIFO nobody writes can only block, they get min(S, 15))
  --shard I/N     only the cases whose index % N == I - 1
  --only CLASS    only these families (names or numbers below, comma-separated) or case ids
                  (shell globs, e.g. 'maps-pcd-*'); combinable with --shard
  --list          print the case list (id, family, description, command) and exit

Python 3.11 standard library only. The case list is generated deterministically from the
source tree's config/ files (and, for family 9, the plugin file names next to the binary):
same inputs, same list, same ids, every run. Each case runs in DIR/cases/ID/ (its generated
files, stdout.txt, stderr.txt, and for fly/bench its `out/`, removed again when the case is ok).
Commands run with that directory as the working directory; every path in them is absolute.

Case families (mutations are textual: each numeric token of a YAML file outside comments,
one at a time, is replaced by a hostile value):
  1 problems      `mavplan plan FILE --time-limit 0.2` on config/problems/*.yaml and on the
                  world files they reference (config/worlds/*.yaml): every numeric token x
                  the full value set; each top-level key deleted, and duplicated; number
                  lists shortened, lengthened, nested.
  2 registry      `mavplan plan boxes.yaml --planners FILE --planner ID --time-limit 0.2`:
                  config/planners.yaml's numeric tokens x the full set; every OMPL/mavplan
                  parameter each planner type declares (`mavplan plugins --json`, table
                  below) set to hostile values; unknown names, unknown / wrong-kind types,
                  params of the wrong YAML type, bad sampler / termination / smooth /
                  default_planner / plugin_path.
  3 missions      `mavplan fly FILE --speed 50 --quiet --out DIR/cases/ID/out` on line_x
                  (full set) and forest_moving (short set), timeouts.mission_s cut to 20
                  (unless it is the token under test) and paths absolute; the SimDrone's
                  parameters (plugins/drone_sim/README.md) added with hostile values;
                  top-level keys deleted / duplicated; waypoint CSVs; `--speed` values.
  4 perception    config/perception.yaml's tokens (and the ransac / height ground methods,
                  outlier removal enabled) in a forest_moving flight.
  5 sim_worlds    config/sim_worlds/*.yaml tokens in a line_x flight pointing at the world.
  6 bench         `mavplan bench FILE --out DIR/cases/ID/out --jobs 1` on the config/bench
                  files cut down to be quick (runs 1, one or two planners, one world; mapping:
                  1 pose, 1 generated scan, 200 queries; mission sweeps: 1 seed of a 20 s
                  mission at x50), every numeric token substituted.
  7 maps          wall_gap.bt and pillars.pcd (from config/problems): truncated at 10
                  lengths, 30 single-bit flips (20 in the header), header values replaced,
                  header lines deleted, NaN / inf / 1e39 / text coordinates, too few / too many
                  points, CRLF, empty file, one format under the other's extension.
  8 special_files /dev/zero, /dev/null, a FIFO, a directory, a missing path, a 0-byte file and
                  a 200 MB sparse file as every input path (problem, registry, mission, world,
                  octomap, pcd, sim world, perception, waypoints csv, bench, plugin --check).
  9 plugins       MAVPLAN_PLUGIN_PATH at a folder holding random bytes as a .so, truncated
                  copies of the real plugins (under their own name, shadowing the real one, and
                  under a new name), text / empty / linker-script / FIFO / directory / symlink
                  "libraries", a non-plugin ELF library; hostile MAVPLAN_PLUGIN_PATH values;
                  `mavplan plugins`, `plan boxes.yaml`, `plugins --check LIB`.
 10 cli           hostile option values: plan --time-limit / --seed / --planner, bench --jobs /
                  --shard / --runs, fly --seed / --planner / --map / --out, generate, settings.

Value sets: full = .nan .inf -.inf 1e308 -1e308 0 -1 1e-9 1e18 abc [] {};
short = .nan .inf 0 -1 1e18 abc; tiny = .nan -1 1e18. A line whose shape (numbers blanked)
already occurred twice in the same file (the 3rd and later trunk of a forest, etc.) gets the
tiny set. Which set a file gets is written next to it in the generator below.

Classification (first rule that matches wins):
  hang     the case ran past its timeout (process group killed: SIGTERM, 3 s, SIGKILL)
  crash    killed by a signal, or exit 132/134/135/136/139, or stderr has 'terminate called',
           'Assertion', 'AddressSanitizer', 'runtime error:', 'stack smashing', 'double free',
           'malloc(): ' / 'free(): '; for bench cases also a run recorded in out/results.csv as
           'crashed: signal' (not counted when the case's mutated token is memory_limit_mb,
           whose runs are meant to die)
  unclear  exit 2 without a line starting 'mavplan: error:'; any exit other than 0, 1, 2; or
           a 'mavplan: error:' line carrying a raw library message (bad conversion, yaml-cpp,
           invalid node, std::, basic_string, stoi/stod, bad_alloc, ...) that names no file
           (no NAME.yaml / .bt / .pcd / .so / .csv and no :line:col)
  ok       everything else: exit 0 or 1, or exit 2 with a 'mavplan: error:' line
Every case runs with a soft address-space limit of 4 GiB and no core files, so an input that
makes mavplan allocate without bound ends as bad_alloc (crash or unclear) instead of
exhausting the machine.

Outputs: DIR/results.csv (id, class, exit, seconds, description, command, first stderr
line, key line: the 'mavplan: error:' / crash line), DIR/summary.md (family x class tally,
distinct non-ok messages, every non-ok case with its command). Progress on stderr.
Exit status 0 when no case crashed or hung, else 1.
"""

import argparse
import collections
import concurrent.futures
import csv
import fnmatch
import glob
import os
import random
import re
import resource
import shlex
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

SRC = Path(__file__).resolve().parent.parent
CFG = SRC / "config"

FAMILIES = ["problems", "registry", "missions", "perception", "sim_worlds", "bench", "maps",
            "special_files", "plugins", "cli"]

FULL = [("nan", ".nan"), ("inf", ".inf"), ("ninf", "-.inf"), ("1e308", "1e308"),
        ("n1e308", "-1e308"), ("zero", "0"), ("m1", "-1"), ("1em9", "1e-9"), ("1e18", "1e18"),
        ("abc", "abc"), ("list", "[]"), ("map", "{}")]
_BY = dict(FULL)
SHORT = [(n, _BY[n]) for n in ("nan", "inf", "zero", "m1", "1e18", "abc")]
TINY = [(n, _BY[n]) for n in ("nan", "m1", "1e18")]
# Values for planner parameters added by name (family 2): a cut of the full set.
PARAM_VALUES = [(n, _BY[n]) for n in ("nan", "inf", "m1", "1e18", "abc", "list")]

# Parameters per planner type, as `mavplan plugins --json` of the tested build declares them
# (name, declared range). Hard-coded so that the case list does not depend on running the binary.
TYPE_PARAMS = {
    "mavplan::AStar": ["max_expansions", "resolution_m"],
    "mavplan::TrajectoryAwareRRTstar": [
        "attempts", "ball_radius_m", "delay_collision_checking", "fail_safe_distance_m",
        "focus_search", "goal_bias", "informed_sampling", "new_state_rejection",
        "number_sampling_attempts", "ordered_sampling", "ordering_batch_size",
        "points_per_attempt", "prune_threshold", "pruned_measure", "range", "refine_time_s",
        "rewire_factor", "sample_rejection", "tree_pruning", "trigger_distance_m",
        "use_admissible_heuristic", "use_k_nearest"],
    "ompl::geometric::RRTstar": [
        "delay_collision_checking", "focus_search", "goal_bias", "informed_sampling",
        "new_state_rejection", "number_sampling_attempts", "ordered_sampling",
        "ordering_batch_size", "prune_threshold", "pruned_measure", "range", "rewire_factor",
        "sample_rejection", "tree_pruning", "use_admissible_heuristic", "use_k_nearest"],
    "ompl::geometric::RRTConnect": ["intermediate_states", "range"],
    "ompl::geometric::RRT": ["goal_bias", "intermediate_states", "range"],
    "ompl::geometric::InformedRRTstar": [
        "delay_collision_checking", "goal_bias", "number_sampling_attempts", "ordered_sampling",
        "ordering_batch_size", "prune_threshold", "range", "rewire_factor", "use_k_nearest"],
    "ompl::geometric::SORRTstar": [
        "delay_collision_checking", "goal_bias", "number_sampling_attempts", "ordered_sampling",
        "ordering_batch_size", "prune_threshold", "range", "rewire_factor", "use_k_nearest"],
    "ompl::geometric::BITstar": [
        "delay_rewiring_to_first_solution", "drop_unconnected_samples_on_prune",
        "find_approximate_solutions", "prune_threshold_as_fractional_cost_change",
        "rewire_factor", "samples_per_batch", "stop_on_each_solution_improvement",
        "use_graph_pruning", "use_just_in_time_sampling", "use_k_nearest",
        "use_strict_queue_ordering"],
    "ompl::geometric::PRMstar": [],
    "ompl::geometric::LazyPRMstar": [],
    "ompl::geometric::FMT": ["cache_cc", "extended_fmt", "heuristics", "num_samples",
                             "radius_multiplier", "use_k_nearest"],
}
ELLIPSOID_PARAMS = ["conjugate_diameter_m", "transverse_margin_m", "fallback_probability",
                    "near_obstacle_distance_m", "vehicle_sphere_radius_m",
                    "vehicle_sphere_probability", "max_bound_rejections"]

# SimDrone parameters (plugins/drone_sim/README.md). The brief's six get the full set.
SIM_PARAMS_FULL = ["lidar_offset_z_m", "start_x_m", "lidar_max_range_m", "lidar_rate_hz",
                   "max_speed_mps", "physics_rate_hz"]
SIM_PARAMS_OTHER = [
    "start_y_m", "start_z_m", "start_yaw_deg", "body_radius_m", "velocity_time_constant_s",
    "max_accel_mps2", "max_yaw_rate_rps", "command_timeout_s", "takeoff_speed_mps",
    "land_speed_mps", "odometry_rate_hz", "odometry_position_noise_m",
    "odometry_velocity_noise_mps", "lidar_rings", "lidar_min_elevation_deg",
    "lidar_max_elevation_deg", "lidar_azimuth_resolution_deg", "lidar_min_range_m",
    "lidar_range_noise_m", "lidar_offset_x_m", "lidar_offset_y_m", "lidar_pitch_deg",
    "track_interval_s"]

CASE = "@CASE@"          # replaced by the case directory (file contents, argv, env)
MAV = "@MAVPLAN@"        # replaced by the binary under test (argv)

# --------------------------------------------------------------------------------------------
# text mutation helpers

NUM_RE = re.compile(r"(?<![\w.+\-/:@~])[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?(?![\w.\-/:@])")


def comment_start(line):
    in_s = in_d = False
    for i, ch in enumerate(line):
        opens = i == 0 or line[i - 1] in " [{,:"
        if ch == "'" and not in_d and (in_s or opens):
            in_s = not in_s
        elif ch == '"' and not in_s and (in_d or opens):
            in_d = not in_d
        elif ch == "#" and not in_s and not in_d and (i == 0 or line[i - 1] in " \t"):
            return i
    return len(line.rstrip("\n"))


def num_tokens(text):
    """Numeric tokens outside comments: dicts with start, end, line, col, tok, key, idx, in_list,
    repeated (the line's shape was seen twice before)."""
    out, pos, shapes = [], 0, collections.Counter()
    for lineno, line in enumerate(text.splitlines(keepends=True), 1):
        code = line[:comment_start(line)]
        shape = NUM_RE.sub("N", code).strip()
        shapes[shape] += 1
        for m in NUM_RE.finditer(code):
            prefix = code[:m.start()]
            keys = re.findall(r"([A-Za-z_][\w]*)\s*:", prefix)
            key = keys[-1] if keys else "-"
            if key in ("description", "name"):   # free text
                continue
            depth = prefix.count("[") - prefix.count("]")
            idx = ""
            if depth > 0:
                last = prefix.rfind("[")
                idx = "[%d]" % prefix[last:].count(",")
            out.append(dict(start=pos + m.start(), end=pos + m.end(), line=lineno,
                            col=m.start() + 1, tok=m.group(0), key=key, idx=idx,
                            in_list=depth > 0, repeated=shapes[shape] > 2))
        pos += len(line)
    return out


def token_mutations(text, values, list_values=None):
    """(index, token, value name, value, mutated text, short location) for every token x value."""
    for i, t in enumerate(num_tokens(text)):
        vals = values
        if list_values is not None and t["in_list"]:
            vals = list_values
        if t["repeated"]:
            vals = [v for v in vals if v in TINY] or TINY
        for vn, vv in vals:
            loc = "%d:%d %s%s=%s" % (t["line"], t["col"], t["key"], t["idx"], t["tok"])
            yield i, t, vn, vv, text[:t["start"]] + vv + text[t["end"]:], loc


def top_level_blocks(text):
    """[(key, block text)] for the top-level keys of a simple YAML file."""
    lines = text.splitlines(keepends=True)
    blocks, cur = [], None
    for line in lines:
        m = re.match(r"([A-Za-z_][\w]*)\s*:", line)
        if m:
            cur = [m.group(1), line]
            blocks.append(cur)
        elif cur is not None and (line.startswith((" ", "\t")) or not line.strip()
                                  or line.lstrip().startswith("#")):
            cur[1] += line
    return [(k, b) for k, b in blocks]


def key_mutations(text):
    """('del'|'dup', key, text) for every top-level key."""
    out = []
    for key, block in top_level_blocks(text):
        out.append(("del", key, text.replace(block, "", 1)))
        tail = text if text.endswith("\n") else text + "\n"
        out.append(("dup", key, tail + (block if block.endswith("\n") else block + "\n")))
    return out


SEQ_RE = re.compile(r"\[([^\[\]]*)\]")


def list_mutations(text):
    """Flow sequences of numbers: drop the last element, add one, nest it, one string element."""
    out = []
    n = 0
    for m in SEQ_RE.finditer(text):
        items = [s.strip() for s in m.group(1).split(",")]
        if not items or not all(re.fullmatch(r"[-+]?[\d.eE+-]+", s) for s in items):
            continue
        line = text.count("\n", 0, m.start()) + 1
        for tag, repl in (("short", "[" + ", ".join(items[:-1]) + "]"),
                          ("long", "[" + ", ".join(items + ["1"]) + "]"),
                          ("nested", "[" + m.group(0) + "]"),
                          ("str", "[" + ", ".join(['"x"'] + items[1:]) + "]")):
            out.append((n, line, tag, m.group(0), repl, text[:m.start()] + repl + text[m.end():]))
        n += 1
    return out


def absolutize(text, base_dir):
    """./ and ../ paths in a YAML text made absolute against base_dir."""
    def repl(m):
        return os.path.normpath(os.path.join(str(base_dir), m.group(1)))
    return re.sub(r"(?<=[\s\[{,:])(\.\.?/[^\s,}\]#]+)", repl, text)


def sub1(text, pattern, repl, count=1):
    new, n = re.subn(pattern, repl, text, count=count, flags=re.M)
    if n == 0:
        raise RuntimeError("generator: pattern %r not found" % pattern)
    return new


# --------------------------------------------------------------------------------------------
# cases


class Case:
    __slots__ = ("id", "family", "desc", "argv", "files", "env", "timeout_cap", "bench",
                 "check_children", "index")

    def __init__(self, cid, family, desc, argv, files=None, env=None, timeout_cap=None,
                 bench=False, check_children=True):
        self.id, self.family, self.desc, self.argv = cid, family, desc.replace("\n", " "), argv
        self.files = files or {}
        self.env = env or {}
        self.timeout_cap = timeout_cap
        self.bench = bench
        self.check_children = check_children
        self.index = -1


def plan_argv(problem, *extra):
    return [MAV, "plan", problem, "--time-limit", "0.2", *extra]


def fly_argv(mission, speed="50"):
    return [MAV, "fly", mission, "--speed", speed, "--quiet", "--out", CASE + "/out"]


def bench_argv(bench):
    return [MAV, "bench", bench, "--out", CASE + "/out", "--jobs", "1"]


def short_mission(name, world=None, perception=None):
    """A mission of config/missions/NAME.yaml with absolute paths and mission_s 20."""
    p = CFG / "missions" / (name + ".yaml")
    text = absolutize(p.read_text(), p.parent)
    text = sub1(text, r"mission_s: \d+", "mission_s: 20")
    if world is not None:
        text = sub1(text, r"world_file: [^,}]+", "world_file: " + world)
    if perception is not None:
        text = sub1(text, r"^perception: .*$", "perception: " + perception)
    return text


def gen_problems(cases):
    fam = "problems"
    for p in sorted((CFG / "problems").glob("*.yaml")):
        stem = p.stem
        base = absolutize(p.read_text(), p.parent)
        argv = plan_argv(CASE + "/problem.yaml")
        rel = "problems/" + p.name
        for i, t, vn, vv, text, loc in token_mutations(base, FULL):
            cases.append(Case("problems-%s-t%03d-%s" % (stem, i, vn), fam,
                              "%s:%s -> %s" % (rel, loc, vv), argv, {"problem.yaml": text}))
        for op, key, text in key_mutations(base):
            cases.append(Case("problems-%s-%s-%s" % (stem, op, key), fam,
                              "%s: top-level key '%s' %s" % (rel, key,
                                                             "deleted" if op == "del" else "duplicated"),
                              argv, {"problem.yaml": text}))
        for n, line, tag, old, new, text in list_mutations(base):
            cases.append(Case("problems-%s-s%02d-%s" % (stem, n, tag), fam,
                              "%s:%d list %s -> %s" % (rel, line, old, new), argv,
                              {"problem.yaml": text}))
        # the world files the problem references
        m = re.search(r"^world: (\S+\.ya?ml)\s*$", base, re.M)
        if m:
            wpath = Path(m.group(1))
            wbase = wpath.read_text()
            ptext = base.replace(m.group(0), "world: " + CASE + "/world.yaml")
            wrel = os.path.relpath(wpath, CFG)
            wstem = "world_" + wpath.stem
            for i, t, vn, vv, text, loc in token_mutations(wbase, FULL):
                cases.append(Case("problems-%s-t%03d-%s" % (wstem, i, vn), fam,
                                  "%s (via %s):%s -> %s" % (wrel, rel, loc, vv), argv,
                                  {"problem.yaml": ptext, "world.yaml": text}))
            for op, key, text in key_mutations(wbase):
                cases.append(Case("problems-%s-%s-%s" % (wstem, op, key), fam,
                                  "%s: top-level key '%s' %s" % (wrel, key,
                                                                 "deleted" if op == "del" else "duplicated"),
                                  argv, {"problem.yaml": ptext, "world.yaml": text}))
            for n, line, tag, old, new, text in list_mutations(wbase):
                cases.append(Case("problems-%s-s%02d-%s" % (wstem, n, tag), fam,
                                  "%s:%d list %s -> %s" % (wrel, line, old, new), argv,
                                  {"problem.yaml": ptext, "world.yaml": text}))


def registry_ids(text):
    """{section: [(id, type)]} of a registry text."""
    out = {"samplers": [], "planners": []}
    section, cur = None, None
    for line in text.splitlines():
        if re.match(r"^(samplers|planners):", line):
            section = line.split(":")[0]
            continue
        if re.match(r"^\S", line):
            section = None
            continue
        m = re.match(r"^  (\w+):\s*$", line)
        if section and m:
            cur = [m.group(1), None]
            out[section].append(cur)
            continue
        m = re.match(r"^    type:\s*(\S+)", line)
        if section and cur and m:
            cur[1] = m.group(1)
    return {k: [tuple(x) for x in v] for k, v in out.items()}


def reg_block(lines, section, rid):
    """(start, end) line indices of an id's block (the id line excluded)."""
    in_sec = False
    for i, line in enumerate(lines):
        if re.match(r"^%s:" % section, line):
            in_sec = True
            continue
        if in_sec and re.match(r"^\S", line):
            in_sec = False
        if in_sec and line.rstrip("\n") == "  %s:" % rid:
            j = i + 1
            while j < len(lines) and lines[j].startswith("    "):
                j += 1
            return i, j
    raise RuntimeError("generator: no %s.%s" % (section, rid))


def reg_set_param(text, section, rid, name, value):
    lines = text.splitlines(keepends=True)
    i, j = reg_block(lines, section, rid)
    for k in range(i + 1, j):
        if lines[k].startswith("    params: {"):
            s = lines[k].rstrip("\n")
            pat = r"(?<=[{ ,])%s: [^,}]*" % re.escape(name)
            if re.search(pat, s):   # replace the value already given
                lines[k] = re.sub(pat, lambda m: "%s: %s" % (name, value), s, count=1) + "\n"
            else:
                lines[k] = s[:s.rfind("}")] + ", %s: %s}\n" % (name, value)
            return "".join(lines)
    lines.insert(i + 1, "    params: {%s: %s}\n" % (name, value))
    return "".join(lines)


def reg_set_key(text, section, rid, key, value):
    lines = text.splitlines(keepends=True)
    i, j = reg_block(lines, section, rid)
    for k in range(i + 1, j):
        if re.match(r"^    %s:" % key, lines[k]):
            lines[k] = "    %s: %s\n" % (key, value)
            return "".join(lines)
    lines.insert(i + 1, "    %s: %s\n" % (key, value))
    return "".join(lines)


def gen_registry(cases):
    fam = "registry"
    p = CFG / "planners.yaml"
    base = p.read_text()
    ids = registry_ids(base)
    planners = ids["planners"]
    boxes = str(CFG / "problems" / "boxes.yaml")

    def add(cid, desc, text, pid):
        argv = [MAV, "plan", boxes, "--planners", CASE + "/planners.yaml", "--time-limit", "0.2"]
        if pid:
            argv += ["--planner", pid]
        cases.append(Case("registry-" + cid, fam, desc, argv, {"planners.yaml": text}))

    # numeric tokens of the file, run with the planner that reads them
    lines = base.splitlines()
    for i, t, vn, vv, text, loc in token_mutations(base, FULL):
        owner = None
        for k in range(t["line"] - 1, -1, -1):
            m = re.match(r"^  (\w+):\s*$", lines[k])
            if m:
                owner = m.group(1)
                break
        pid = owner if owner in dict(planners) else planners[0][0]  # samplers: improved_rrtstar
        add("t%03d-%s" % (i, vn), "planners.yaml:%s -> %s (--planner %s)" % (loc, vv, pid), text, pid)
    for op, key, text in key_mutations(base):
        add("%s-%s" % (op, key), "planners.yaml: top-level key '%s' %s" %
            (key, "deleted" if op == "del" else "duplicated"), text, None)
    # every declared parameter of every type (one id per type)
    done_types = set()
    for pid, ptype in planners:
        if ptype in done_types or ptype not in TYPE_PARAMS:
            continue
        done_types.add(ptype)
        for name in TYPE_PARAMS[ptype]:
            for vn, vv in PARAM_VALUES:
                add("p-%s-%s-%s" % (pid, name, vn), "%s (%s) params.%s: %s" % (pid, ptype, name, vv),
                    reg_set_param(base, "planners", pid, name, vv), pid)
        # wrong YAML types and near-misses on the first parameter
        if TYPE_PARAMS[ptype]:
            name = TYPE_PARAMS[ptype][0]
            for tag, vv in (("true", "true"), ("quoted", '"1"'), ("hex", "0x10"),
                            ("underscore", "1_000"), ("dots", "1.2.3"), ("half", "0.5"),
                            ("two", "2"), ("null", "~"), ("space", '" 1 "'), ("big_int", "99999999999999999999")):
                add("w-%s-%s-%s" % (pid, name, tag), "%s (%s) params.%s: %s" % (pid, ptype, name, vv),
                    reg_set_param(base, "planners", pid, name, vv), pid)
    for vn, vv in FULL:
        for name in ELLIPSOID_PARAMS:
            add("e-%s-%s" % (name, vn), "samplers.ellipsoid.params.%s: %s (--planner improved_rrtstar)"
                % (name, vv), reg_set_param(base, "samplers", "ellipsoid", name, vv), "improved_rrtstar")
    # per id: unknown names, unknown types, params of the wrong shape, bad keys
    for pid, ptype in planners:
        variants = [
            ("unknown-param", "params: {bogus_param: 1}", reg_set_param(base, "planners", pid, "bogus_param", "1")),
            ("unknown-type", "type: ompl::geometric::Nope", reg_set_key(base, "planners", pid, "type", "ompl::geometric::Nope")),
            ("params-scalar", "params: 5", reg_set_key(base, "planners", pid, "params", "5")),
            ("params-list", "params: [1, 2]", reg_set_key(base, "planners", pid, "params", "[1, 2]")),
            ("params-null", "params: (null)", reg_set_key(base, "planners", pid, "params", "")),
            ("params-nested", "params: {range: {a: 1}}", reg_set_key(base, "planners", pid, "params", "{range: {a: 1}}")),
            ("type-missing", "no type", reg_del_key(base, "planners", pid, "type")),
        ]
        for tag, what, text in variants:
            add("k-%s-%s" % (pid, tag), "%s: %s" % (pid, what), text, pid)
    rc = "rrtconnect"
    odd = [
        ("type-sampler", "planners", rc, "type", "mavplan::EllipsoidSampler"),
        ("type-drone", "planners", rc, "type", "mavplan::SimDrone"),
        ("type-map", "planners", rc, "type", "mavplan::RTreeMap"),
        ("type-empty", "planners", rc, "type", '""'),
        ("type-number", "planners", rc, "type", "42"),
        ("type-list", "planners", rc, "type", "[ompl::geometric::RRT]"),
        ("sampler-unknown", "planners", rc, "sampler", "nope"),
        ("sampler-list", "planners", rc, "sampler", "[ellipsoid]"),
        ("sampler-number", "planners", rc, "sampler", "42"),
        ("termination-bad", "planners", rc, "termination", "forever"),
        ("termination-number", "planners", rc, "termination", "1"),
        ("smooth-bad", "planners", rc, "smooth", "nurbs"),
        ("smooth-list", "planners", rc, "smooth", "[bspline]"),
        ("description-map", "planners", rc, "description", "{a: 1}"),
        ("unknown-key", "planners", rc, "colour", "red"),
        ("informed-sampler", "planners", "informed_rrtstar", "sampler", "ellipsoid"),
        ("bitstar-sampler", "planners", "bitstar", "sampler", "uniform"),
        ("sampler-type-planner", "samplers", "ellipsoid", "type", "ompl::geometric::RRT"),
        ("sampler-type-unknown", "samplers", "ellipsoid", "type", "mavplan::Nope"),
        ("sampler-type-empty", "samplers", "ellipsoid", "type", '""'),
        ("sampler-params-list", "samplers", "ellipsoid", "params", "[4.0]"),
        ("sampler-unknown-param", "samplers", "ellipsoid", "params", "{bogus: 1}"),
    ]
    for tag, sec, rid, key, vv in odd:
        pid = rid if sec == "planners" else "improved_rrtstar"
        add("o-" + tag, "%s.%s.%s: %s" % (sec, rid, key, vv), reg_set_key(base, sec, rid, key, vv), pid)
    tops = [
        ("default-unknown", "default_planner: nope", sub1(base, r"^default_planner: .*$", "default_planner: nope")),
        ("default-empty", 'default_planner: ""', sub1(base, r"^default_planner: .*$", 'default_planner: ""')),
        ("default-list", "default_planner: [rrt]", sub1(base, r"^default_planner: .*$", "default_planner: [rrt]")),
        ("default-number", "default_planner: 42", sub1(base, r"^default_planner: .*$", "default_planner: 42")),
        ("planners-empty", "planners: {}", base[:base.index("\nplanners:")] + "\nplanners: {}\n"),
        ("planners-list", "planners: [rrt]", base[:base.index("\nplanners:")] + "\nplanners: [rrt]\n"),
        ("planners-scalar", "planners: 5", base[:base.index("\nplanners:")] + "\nplanners: 5\n"),
        ("samplers-list", "samplers: []", re.sub(r"(?ms)^samplers:.*?(?=^planners:)", "samplers: []\n", base)),
        ("plugin-path-missing", "plugin_path: [/nonexistent]", base + "plugin_path: [/nonexistent/dir]\n"),
        ("plugin-path-devnull", "plugin_path: /dev/null", base + "plugin_path: /dev/null\n"),
        ("plugin-path-number", "plugin_path: 5", base + "plugin_path: 5\n"),
        ("plugin-path-map", "plugin_path: {a: 1}", base + "plugin_path: {a: 1}\n"),
        ("plugin-path-root", "plugin_path: [/]", base + "plugin_path: [/]\n"),
        ("dup-id", "planners.rrtconnect defined twice", base.replace(
            "  rrt:\n", "  rrtconnect:\n    type: ompl::geometric::RRT\n  rrt:\n", 1)),
        ("tabs", "a tab in the indentation", base.replace("  rrtconnect:\n    type:", "  rrtconnect:\n\ttype:", 1)),
        ("bom", "UTF-8 byte-order mark", "\ufeff" + base),
        ("nul", "a NUL byte in the middle", base.replace("planners:", "plan\0ners:", 1)),
        ("scalar-doc", "the whole file a scalar", "hello\n"),
        ("list-doc", "the whole file a list", "[1, 2, 3]\n"),
        ("multi-doc", "two YAML documents", base + "---\n" + base),
        ("anchor-bomb", "billion-laughs aliases", _laughs()),
        ("deep", "10000 nested flow lists", "planners: " + "[" * 10000 + "]" * 10000 + "\n"),
        ("unclosed", "unterminated flow map", base.replace("{conjugate_diameter_m: 4.0}", "{conjugate_diameter_m: 4.0", 1)),
        ("long-id", "a 100 kB planner id", base + "  " + "x" * 100000 + ":\n    type: ompl::geometric::RRT\n"),
    ]
    for tag, what, text in tops:
        add("x-" + tag, "planners.yaml: " + what, text, None if tag.startswith(("default", "planners", "scalar", "list-doc")) else "rrtconnect")


def reg_del_key(text, section, rid, key):
    lines = text.splitlines(keepends=True)
    i, j = reg_block(lines, section, rid)
    return "".join(l for k, l in enumerate(lines) if not (i < k < j and re.match(r"^    %s:" % key, l)))


def _laughs():
    out = ["a0: &a0 [lol, lol, lol, lol, lol, lol, lol, lol, lol]"]
    for i in range(1, 10):
        out.append("a%d: &a%d [%s]" % (i, i, ", ".join(["*a%d" % (i - 1)] * 9)))
    out.append("default_planner: rrtconnect")
    out.append("planners: {rrtconnect: {type: ompl::geometric::RRTConnect, description: *a9}}")
    return "\n".join(out) + "\n"


def gen_missions(cases):
    fam = "missions"
    argv = fly_argv(CASE + "/mission.yaml")
    for name, values in (("line_x", FULL), ("forest_moving", SHORT)):
        base = short_mission(name)
        rel = "missions/%s.yaml" % name
        for i, t, vn, vv, text, loc in token_mutations(base, values):
            cases.append(Case("missions-%s-t%03d-%s" % (name, i, vn), fam,
                              "%s (mission_s 20):%s -> %s" % (rel, loc, vv), argv, {"mission.yaml": text}))
        if name == "line_x":
            for op, key, text in key_mutations(base):
                cases.append(Case("missions-%s-%s-%s" % (name, op, key), fam,
                                  "%s: top-level key '%s' %s" % (rel, key, "deleted" if op == "del" else "duplicated"),
                                  argv, {"mission.yaml": text}))
    base = short_mission("line_x")
    for pname in SIM_PARAMS_FULL + SIM_PARAMS_OTHER:
        vals = FULL if pname in SIM_PARAMS_FULL else TINY
        for vn, vv in vals:
            text = sub1(base, r"(params: \{world_file: [^}]*)\}", r"\1, %s: %s}" % (pname, vv.replace("\\", "")))
            cases.append(Case("missions-drone-%s-%s" % (pname, vn), fam,
                              "line_x: drone.params.%s: %s" % (pname, vv), argv, {"mission.yaml": text}))
    for tag, what in (("lidar_enabled-abc", "lidar_enabled: abc"), ("lidar_enabled-2", "lidar_enabled: 2"),
                      ("lidar_enabled-false", "lidar_enabled: false"), ("bogus", "bogus_param_m: 1"),
                      ("seed-m1", "seed: -1"), ("seed-huge", "seed: 1e30"), ("seed-frac", "seed: 0.5"),
                      ("lidar_rings-frac", "lidar_rings: 2.5"),
                      ("elev-inverted", "lidar_min_elevation_deg: 30, lidar_max_elevation_deg: -30"),
                      ("ranges-inverted", "lidar_min_range_m: 50, lidar_max_range_m: 1"),
                      ("start-outside", "start_x_m: 1000"),
                      ("start-inside-ground", "start_z_m: -5"),
                      ("start-high", "start_z_m: 25")):
        text = sub1(base, r"(params: \{world_file: [^}]*)\}", r"\1, %s}" % what)
        cases.append(Case("missions-drone-x-%s" % tag, fam, "line_x: drone.params %s" % what, argv,
                          {"mission.yaml": text}))
    structural = [
        ("drone-type-unknown", "drone.type mavplan::Nope", sub1(base, r"type: mavplan::SimDrone", "type: mavplan::Nope")),
        ("drone-type-planner", "drone.type a planner type", sub1(base, r"type: mavplan::SimDrone", "type: ompl::geometric::RRT")),
        ("map-type-unknown", "map.type mavplan::Nope", sub1(base, r"type: mavplan::RTreeMap", "type: mavplan::Nope")),
        ("map-type-sampler", "map.type a sampler type", sub1(base, r"type: mavplan::RTreeMap", "type: mavplan::EllipsoidSampler")),
        ("map-ringbuffer", "map RingBufferMap size_voxels 1e9", sub1(base, r"map: .*$", "map: {type: mavplan::RingBufferMap, params: {resolution_m: 0.2, size_voxels: 1000000000}}")),
        ("map-octomap-res", "map OctoMapMap resolution_m 1e-9", sub1(base, r"map: .*$", "map: {type: mavplan::OctoMapMap, params: {resolution_m: 1e-9}}")),
        ("map-octomap-probs", "map OctoMapMap prob_hit .nan", sub1(base, r"map: .*$", "map: {type: mavplan::OctoMapMap, params: {prob_hit: .nan}}")),
        ("planner-unknown", "planner: nope", sub1(base, r"^planner: .*$", "planner: nope")),
        ("planner-list", "planner: [rrt]", sub1(base, r"^planner: .*$", "planner: [rrt]")),
        ("waypoints-one", "one waypoint", sub1(base, r"^waypoints: .*$", "waypoints: [[0, 0, 3]]")),
        ("waypoints-empty", "no waypoints", sub1(base, r"^waypoints: .*$", "waypoints: []")),
        ("waypoints-same", "two identical waypoints", sub1(base, r"^waypoints: .*$", "waypoints: [[0, 0, 3], [0, 0, 3]]")),
        ("waypoints-far", "a waypoint 1e6 m away", sub1(base, r"^waypoints: .*$", "waypoints: [[0, 0, 3], [1000000, 0, 3]]")),
        ("waypoints-outside", "a waypoint outside the world bounds", sub1(base, r"^waypoints: .*$", "waypoints: [[0, 0, 3], [100, 0, 3]]")),
        ("waypoints-underground", "a waypoint below ground", sub1(base, r"^waypoints: .*$", "waypoints: [[0, 0, 3], [20, 0, -5]]")),
        ("waypoints-2d", "2-D waypoints", sub1(base, r"^waypoints: .*$", "waypoints: [[0, 0], [50, 0]]")),
        ("waypoints-many", "10000 waypoints", sub1(base, r"^waypoints: .*$", "waypoints: [" + ", ".join("[%g, 0, 3]" % (i * 0.005) for i in range(10000)) + "]")),
        ("waypoints-scalar", "waypoints: 5", sub1(base, r"^waypoints: .*$", "waypoints: 5")),
        ("waypoints-csv-map", "waypoints: {csv: []}", sub1(base, r"^waypoints: .*$", "waypoints: {csv: []}")),
        ("robot-radius-huge", "robot.radius_m 100", sub1(base, r"robot: .*$", "robot: {radius_m: 100}")),
        ("robot-shape-box", "robot: box shape", sub1(base, r"robot: .*$", "robot: {shape: box, size_m: [1, 1, 1]}")),
        ("perception-inline-bad", "perception: {merge_scans: .nan}", sub1(base, r"^perception: .*$", "perception: {perception: {merge_scans: .nan}}")),
        ("perception-number", "perception: 5", sub1(base, r"^perception: .*$", "perception: 5")),
        ("motion-on", "motion enabled with voxel_m 1e-9", base + "motion: {enabled: true, voxel_m: 1e-9}\n"),
        ("motion-range", "motion enabled with max_range_m 1e18", base + "motion: {enabled: true, max_range_m: 1e18}\n"),
        ("motion-minh", "motion enabled with min_height_m .nan", base + "motion: {enabled: true, min_height_m: .nan}\n"),
        ("motion-unknown", "motion: {bogus: 1}", base + "motion: {bogus: 1}\n"),
        ("fallback-unknown", "executive.fallback_planner nope", sub1(base, r"^executive:\n", "executive:\n  fallback_planner: nope\n")),
        ("fail-safe-above-margin", "fail_safe_distance_m 5 > safety_margin_m", sub1(base, r"fail_safe_distance_m: [\d.]+", "fail_safe_distance_m: 5")),
        ("takeoff-huge", "executive.takeoff_altitude_m 9999", sub1(base, r"^executive:\n", "executive:\n  takeoff_altitude_m: 9999\n")),
        ("alt-inverted", "min_altitude_m 10 > max_altitude_m 1", sub1(base, r"^executive:\n", "executive:\n  min_altitude_m: 10\n  max_altitude_m: 1\n")),
        ("spline-degree-0", "estimator.spline_degree 0", sub1(base, r"^estimator:\n", "estimator:\n  spline_degree: 0\n")),
        ("spline-degree-frac", "estimator.spline_degree 2.5", sub1(base, r"^estimator:\n", "estimator:\n  spline_degree: 2.5\n")),
        ("avoid-gt-window", "obs_avoid_distance_m 50 > replanning_distance_m 10", sub1(base, r"obs_avoid_distance_m: [\d.]+", "obs_avoid_distance_m: 50")),
        ("max-failures-huge", "max_consecutive_failures 1e18", sub1(base, r"^executive:\n", "executive:\n  max_consecutive_failures: 1e18\n")),
        ("planners-missing", "planners: /nonexistent.yaml", base + "planners: /nonexistent/planners.yaml\n"),
    ]
    for tag, what, text in structural:
        cases.append(Case("missions-x-" + tag, fam, "line_x: " + what, argv, {"mission.yaml": text}))
    for tag, rows in (("nan", "0,0,3\nnan,nan,nan\n50,0,3\n"), ("text", "x,y,z\n0,0,3\nabc,0,3\n"),
                      ("inf", "0,0,3\ninf,0,3\n"), ("short-row", "0,0,3\n50,0\n"),
                      ("long-row", "0,0,3\n50,0,3,4\n"), ("empty", ""), ("header-only", "x,y,z\n"),
                      ("huge", "0,0,3\n1e308,0,3\n"), ("crlf", "0,0,3\r\n50,0,3\r\n"),
                      ("semicolons", "0;0;3\n50;0;3\n"), ("binary", "\x00\x01\x02\xff\n")):
        text = sub1(base, r"^waypoints: .*$", "waypoints: {csv: %s/wp.csv}" % CASE)
        cases.append(Case("missions-csv-" + tag, fam, "line_x: waypoints from a CSV (%s)" % tag, argv,
                          {"mission.yaml": text, "wp.csv": rows}))
    for name in ("line_x", "forest_moving"):
        for tag, sp in (("nan", "nan"), ("inf", "inf"), ("1e308", "1e308"), ("1em9", "1e-9"),
                        ("zero", "0"), ("m1", "-1"), ("abc", "abc"), ("empty", "")):
            cases.append(Case("missions-speed-%s-%s" % (name, tag), fam,
                              "%s (mission_s 20): fly --speed %r" % (name, sp), fly_argv(CASE + "/mission.yaml", sp),
                              {"mission.yaml": short_mission(name)}))


def gen_perception(cases):
    fam = "perception"
    p = CFG / "perception.yaml"
    base = p.read_text()
    mission = short_mission("forest_moving", perception=CASE + "/perception.yaml")
    argv = fly_argv(CASE + "/mission.yaml")
    for i, t, vn, vv, text, loc in token_mutations(base, FULL):
        cases.append(Case("perception-t%03d-%s" % (i, vn), fam, "perception.yaml:%s -> %s (forest_moving)" % (loc, vv),
                          argv, {"mission.yaml": mission, "perception.yaml": text}))
    alts = {
        "ransac": "  ground: {method: ransac, distance_m: 0.15, max_tilt_deg: 15, max_iterations: 200, min_inliers: 30}\n",
        "height": "  ground: {method: height, height_m: 0.3}\n",
        "outliers": "  outliers: {enabled: true, neighbours: 8, stddev: 1.0}\n",
    }
    for tag, line in alts.items():
        if tag == "outliers":
            variant = sub1(base, r"^  outliers: .*\n", line)
        else:
            variant = sub1(base, r"^  ground: \{method: range_image.*\n", line)
        # mutate only the tokens of the swapped-in line
        start = variant.index(line)
        for i, t, vn, vv, text, loc in token_mutations(line, SHORT):
            text = variant[:start] + text + variant[start + len(line):]
            cases.append(Case("perception-%s-t%02d-%s" % (tag, i, vn), fam,
                              "perception.yaml with %s: %s -> %s" % (line.strip(), loc.split(" ", 1)[1], vv),
                              argv, {"mission.yaml": mission, "perception.yaml": text}))
    for tag, line in (("ground-unknown", "  ground: {method: magic}\n"), ("ground-none", "  ground: {method: none}\n")):
        text = sub1(base, r"^  ground: \{method: range_image.*\n", line)
        cases.append(Case("perception-" + tag, fam, "perception.yaml: " + line.strip(), argv,
                          {"mission.yaml": mission, "perception.yaml": text}))
    for op, key, text in key_mutations(base):
        cases.append(Case("perception-%s-%s" % (op, key), fam, "perception.yaml: top-level key '%s' %s" %
                          (key, "deleted" if op == "del" else "duplicated"), argv,
                          {"mission.yaml": mission, "perception.yaml": text}))


def gen_sim_worlds(cases):
    fam = "sim_worlds"
    mission = short_mission("line_x", world=CASE + "/world.yaml")
    argv = fly_argv(CASE + "/mission.yaml")
    sets = {"empty": FULL, "forest": FULL, "forest_moving": TINY, "long_range": TINY}
    for p in sorted((CFG / "sim_worlds").glob("*.yaml")):
        base = p.read_text()
        values = sets.get(p.stem, TINY)
        rel = "sim_worlds/" + p.name
        for i, t, vn, vv, text, loc in token_mutations(base, values):
            cases.append(Case("sim_worlds-%s-t%03d-%s" % (p.stem, i, vn), fam,
                              "%s:%s -> %s (line_x flight)" % (rel, loc, vv), argv,
                              {"mission.yaml": mission, "world.yaml": text}))
        for op, key, text in key_mutations(base):
            cases.append(Case("sim_worlds-%s-%s-%s" % (p.stem, op, key), fam,
                              "%s: top-level key '%s' %s" % (rel, key, "deleted" if op == "del" else "duplicated"),
                              argv, {"mission.yaml": mission, "world.yaml": text}))
    base = (CFG / "sim_worlds" / "forest_moving.yaml").read_text()
    extra = [
        ("pattern-unknown", "motion pattern spiral", base.replace("pattern: circle", "pattern: spiral", 1)),
        ("waypoints-one", "a waypoints mover with one point",
         base + "  - shape: {type: sphere, radius: 0.5}\n    motion: {pattern: waypoints, points: [[10, 0, 2]], speed_mps: 1.0}\n"),
        ("waypoints-same", "a waypoints mover with two identical points",
         base + "  - shape: {type: sphere, radius: 0.5}\n    motion: {pattern: waypoints, points: [[10, 0, 2], [10, 0, 2]], speed_mps: 1.0}\n"),
        ("line-same", "a line mover with from == to",
         base + "  - shape: {type: sphere, radius: 0.5}\n    motion: {pattern: line, from: [10, 0, 2], to: [10, 0, 2], speed_mps: 1.0}\n"),
        ("time-offset-nan", "time_offset_s .nan", base.replace("speed_mps: 0.8}", "speed_mps: 0.8, time_offset_s: .nan}", 1)),
        ("time-offset-huge", "time_offset_s 1e308", base.replace("speed_mps: 0.8}", "speed_mps: 0.8, time_offset_s: 1e308}", 1)),
        ("phase-nan", "phase_deg .nan", base.replace("speed_mps: 0.8}", "speed_mps: 0.8, phase_deg: .nan}", 1)),
        ("clockwise-abc", "clockwise: abc", base.replace("speed_mps: 0.8}", "speed_mps: 0.8, clockwise: abc}", 1)),
        ("shape-center", "a mover shape with a center", base.replace("shape: {type: sphere, radius: 0.5}", "shape: {type: sphere, radius: 0.5, center: [1, 2, 3]}", 1)),
        ("shape-unknown", "a mover shape torus", base.replace("shape: {type: sphere, radius: 0.5}", "shape: {type: torus, radius: 0.5}", 1)),
        ("forest-dense", "density_per_m2 100 (1e5 trees asked)", base.replace("density_per_m2: 0.08", "density_per_m2: 100", 1)),
        ("forest-gap-impossible", "min_gap_m 100 with density 0.08", base.replace("min_gap_m: 1.0", "min_gap_m: 100", 1)),
        ("forest-area-inverted", "forest area min > max", base.replace("area: {min: [4, -12], max: [13.5, 12]}", "area: {min: [13.5, 12], max: [4, -12]}", 1)),
        ("forest-radius-inverted", "trunk_radius_m [0.3, 0.1]", base.replace("trunk_radius_m: [0.1, 0.3]", "trunk_radius_m: [0.3, 0.1]", 1)),
        ("bounds-inverted", "bounds min > max", base.replace("bounds: {min: [-5, -15, 0], max: [55, 15, 12]}", "bounds: {min: [55, 15, 12], max: [-5, -15, 0]}", 1)),
        ("bounds-flat", "bounds of zero height", base.replace("max: [55, 15, 12]", "max: [55, 15, 0]", 1)),
        ("obstacle-on-start", "a box over the start", base + "obstacles:\n  - {type: box, center: [0, 0, 1], size: [2, 2, 2]}\n"),
        ("obstacles-many", "20000 static spheres", base + "obstacles:\n" + "".join(
            "  - {type: sphere, center: [%g, %g, 8], radius: 0.05}\n" % (i % 200 * 0.3, i // 200 * 0.3 - 15) for i in range(20000))),
    ]
    for tag, what, text in extra:
        cases.append(Case("sim_worlds-x-" + tag, fam, "sim_worlds/forest_moving.yaml: " + what, argv,
                          {"mission.yaml": mission, "world.yaml": text}))


def bench_bases():
    """(stem, base text, extra files, value set for scalars, value set for list tokens)."""
    out = []
    for p in sorted((CFG / "bench").glob("*.yaml")):
        text = p.read_text()
        kind = re.search(r"^kind: (\w+)", text, re.M)
        kind = kind.group(1) if kind else "planning"
        files = {}
        if kind == "planning" and "experiments:" not in text:
            text = sub1(text, r"^runs: \d+", "runs: 1")
            m = re.search(r"^planners: \[([^\]]*)\]", text, re.M)
            pl = [s.strip() for s in m.group(1).split(",")]
            ref = re.search(r"^reference: (\w+)", text, re.M)
            ref = ref.group(1) if ref else pl[0]
            keep = [pl[0]] + ([ref] if ref != pl[0] else pl[1:2])
            text = text.replace(m.group(0), "planners: [%s]" % ", ".join(keep), 1)
            m = re.search(r"^worlds: \[([^\]]*)\]", text, re.M)
            first = sorted(glob.glob(str(p.parent / m.group(1).split(",")[0].strip())))[0]
            text = text.replace(m.group(0), "worlds: [%s]" % first, 1)
            if "time_budget" in text:
                text = sub1(text, r"^time_limit_s: [\d.]+", "time_limit_s: 0.2")
            out.append((p.stem, text, files, FULL, FULL))
        elif kind == "planning":   # maps.yaml: several world forms and experiments
            text = absolutize(text, p.parent)
            text = sub1(text, r"count: 2\}", "count: 1}")
            text = sub1(text, r"planners: \[improved_rrtstar, rrtstar, rrtconnect, astar\]\n    reference: astar",
                        "planners: [rrtconnect]\n    reference: rrtconnect")
            text = sub1(text, r"planners: \[improved_rrtstar, rrtstar_anytime, bitstar\]", "planners: [rrtstar_anytime]")
            text = sub1(text, r"runs: 10", "runs: 1")
            text = sub1(text, r"runs: 5", "runs: 1")
            text = sub1(text, r"time_limit_s: 0.5", "time_limit_s: 0.2")
            out.append((p.stem, text, files, SHORT, TINY))
        elif kind == "mapping":
            text = sub1(text, r"^runs: \d+", "runs: 1")
            text = sub1(text, r"^queries: \d+", "queries: 200")
            text = sub1(text, r"poses: \d+", "poses: 1")
            text = sub1(text, r"^    count: \d+", "    count: 1")
            out.append((p.stem, text, files, SHORT, TINY))
        elif kind == "mission":
            mname = "forest_moving" if "forest_moving" in p.stem else "line_x"
            files = {"mission.yaml": short_mission(mname)}
            text = sub1(text, r"^missions:(?: \[.*\]\n|\n(?:  - .*\n)+)", "missions: [%s/mission.yaml]\n" % CASE)
            text = sub1(text, r"^seeds: .*$", "seeds: {first: 0, count: 1}" if "first" in text else "seeds: [0]")
            text = sub1(text, r"^speed: \d+", "speed: 50")
            out.append((p.stem, text, files, FULL, FULL))
    return out


def gen_bench(cases):
    fam = "bench"
    argv = bench_argv(CASE + "/bench.yaml")
    for stem, base, files, values, list_values in bench_bases():
        rel = "bench/%s.yaml (cut down)" % stem
        for i, t, vn, vv, text, loc in token_mutations(base, values, list_values):
            f = dict(files)
            f["bench.yaml"] = text
            cases.append(Case("bench-%s-t%03d-%s" % (stem, i, vn), fam, "%s:%s -> %s" % (rel, loc, vv), argv, f,
                              bench=True, check_children=t["key"] != "memory_limit_mb"))
        for op, key, text in key_mutations(base):
            f = dict(files)
            f["bench.yaml"] = text
            cases.append(Case("bench-%s-%s-%s" % (stem, op, key), fam, "%s: top-level key '%s' %s" %
                              (rel, key, "deleted" if op == "del" else "duplicated"), argv, f, bench=True))
        if stem == "table1":
            for tag, what, text in (
                    ("planner-unknown", "planners: [nope]", sub1(base, r"^planners: .*$", "planners: [nope]")),
                    ("reference-unknown", "reference: nope", sub1(base, r"^reference: .*$", "reference: nope")),
                    ("worlds-glob-none", "a glob matching nothing", sub1(base, r"^worlds: .*$", "worlds: [/nonexistent/*.yaml]")),
                    ("worlds-empty", "worlds: []", sub1(base, r"^worlds: .*$", "worlds: []")),
                    ("kind-unknown", "kind: magic", sub1(base, r"^kind: .*$", "kind: magic")),
                    ("termination-bad", "termination: never", sub1(base, r"^termination: .*$", "termination: never")),
                    ("generate-huge", "generate forest, seeds count 1e18", sub1(base, r"^worlds: .*$", "worlds: [{generate: forest, seeds: {first: 0, count: 1e18}}]")),
                    ("generate-unknown", "generate: mars", sub1(base, r"^worlds: .*$", "worlds: [{generate: mars, seeds: [0]}]")),
                    ("planners-file-missing", "planners_file: /nonexistent.yaml", base + "planners_file: /nonexistent.yaml\n"),
                    ("timeout-tiny", "timeout_s: 1e-9", base + "timeout_s: 1e-9\n"),
                    ("timeout-nan", "timeout_s: .nan", base + "timeout_s: .nan\n"),
                    ("experiments-empty", "experiments: []", base + "experiments: []\n")):
                cases.append(Case("bench-x-" + tag, fam, "bench/table1.yaml (cut down): " + what, argv,
                                  {"bench.yaml": text}, bench=True))


def find_map_files():
    """.bt / .ot / .pcd files referenced by config/problems/*.yaml, with their problem."""
    out = []
    for p in sorted((CFG / "problems").glob("*.yaml")):
        text = absolutize(p.read_text(), p.parent)
        for m in re.finditer(r"(\S+\.(bt|ot|pcd))\b", text):
            out.append((Path(m.group(1)), p, text, m.group(1)))
    return out


def header_end(data, ext):
    if ext == "pcd":
        i = data.find(b"\nDATA")
        return data.index(b"\n", i + 1) + 1 if i >= 0 else min(len(data), 200)
    i = data.find(b"\ndata\n")
    return i + 6 if i >= 0 else min(len(data), 100)


def gen_maps(cases):
    fam = "maps"
    for mpath, prob, ptext, token in find_map_files():
        ext = mpath.suffix[1:]
        data = mpath.read_bytes()
        L = len(data)
        hdr = header_end(data, ext)
        name = "map." + ext
        problem = ptext.replace(token, CASE + "/" + name)
        argv = plan_argv(CASE + "/problem.yaml")
        stem = "%s_%s" % (mpath.stem, ext)
        rel = os.path.relpath(mpath, CFG)

        def add(tag, what, content, fname=name, prob_text=problem):
            cases.append(Case("maps-%s-%s" % (stem, tag), fam, "%s: %s (%s)" % (rel, what, prob.name), argv,
                              {"problem.yaml": prob_text, fname: content}))

        lengths = sorted({1, 16, hdr // 2, hdr - 1, hdr, hdr + 1, hdr + 8, (hdr + L) // 2, L - 8, L - 1})
        for n in lengths:
            add("trunc%05d" % n, "truncated to %d of %d bytes (header %d)" % (n, L, hdr), data[:n])
        rnd = random.Random("bitflip-" + mpath.name)
        flips = [(rnd.randrange(hdr), rnd.randrange(8)) for _ in range(20)] + \
                [(rnd.randrange(hdr, L), rnd.randrange(8)) for _ in range(10)]
        for k, (pos, bit) in enumerate(flips):
            b = bytearray(data)
            b[pos] ^= 1 << bit
            add("flip%02d" % k, "bit %d of byte %d flipped (%r -> %r)" % (bit, pos, bytes([data[pos]]), bytes([b[pos]])), bytes(b))
        add("empty", "empty file", b"")
        text = data.decode("latin-1")
        head, body = text[:hdr], text[hdr:]
        if ext == "pcd":
            for field in ("POINTS", "WIDTH", "HEIGHT", "SIZE", "COUNT", "VERSION"):
                for vn, vv in (("zero", "0"), ("m1", "-1"), ("1e18", "1e18"), ("abc", "abc"), ("two", "2")):
                    new = re.sub(r"(?m)^%s .*$" % field, "%s %s" % (field, vv if field not in ("SIZE", "COUNT") else " ".join([vv] * 3)), head)
                    add("h-%s-%s" % (field.lower(), vn), "header %s set to %s" % (field, vv), (new + body).encode("latin-1"))
            for vn, vv in (("binary", "binary"), ("compressed", "binary_compressed"), ("abc", "abc"), ("blank", "")):
                add("h-data-%s" % vn, "header DATA %s" % vv, (re.sub(r"(?m)^DATA .*$", "DATA " + vv, head) + body).encode("latin-1"))
            for vn, vv in (("U", "U U U"), ("I", "I I I"), ("abc", "abc abc abc"), ("short", "F")):
                add("h-type-%s" % vn, "header TYPE %s" % vv, (re.sub(r"(?m)^TYPE .*$", "TYPE " + vv, head) + body).encode("latin-1"))
            for vn, vv in (("xy", "x y"), ("rgb", "rgb"), ("none", ""), ("xyzi", "x y z intensity")):
                add("h-fields-%s" % vn, "header FIELDS %s" % vv, (re.sub(r"(?m)^FIELDS .*$", "FIELDS " + vv, head) + body).encode("latin-1"))
            for field in ("VERSION", "FIELDS", "SIZE", "TYPE", "COUNT", "WIDTH", "HEIGHT", "VIEWPOINT", "POINTS", "DATA"):
                add("hdel-%s" % field.lower(), "header line %s deleted" % field,
                    (re.sub(r"(?m)^%s .*\n" % field, "", head) + body).encode("latin-1"))
            add("h-viewpoint-nan", "VIEWPOINT nan", (re.sub(r"(?m)^VIEWPOINT .*$", "VIEWPOINT nan nan nan nan nan nan nan", head) + body).encode("latin-1"))
            rows = body.splitlines()
            for vn, vv in (("nan", "nan"), ("inf", "inf"), ("ninf", "-inf"), ("1e39", "1e39"), ("n1e39", "-1e39"),
                           ("1e308", "1e308"), ("abc", "abc")):
                one = [("%s %s %s" % (vv, vv, vv) if i == 0 else r) for i, r in enumerate(rows)]
                add("c-first-%s" % vn, "first point's coordinates %s" % vv, (head + "\n".join(one) + "\n").encode("latin-1"))
                allr = ["%s %s %s" % (vv, vv, vv)] * len(rows)
                add("c-all-%s" % vn, "every point %s" % vv, (head + "\n".join(allr) + "\n").encode("latin-1"))
                mixed = [r.replace(r.split(" ")[0], vv, 1) if i % 7 == 3 else r for i, r in enumerate(rows)]
                add("c-x-%s" % vn, "x of every 7th point %s" % vv, (head + "\n".join(mixed) + "\n").encode("latin-1"))
            add("c-half", "half the points missing (POINTS unchanged)", (head + "\n".join(rows[:len(rows) // 2]) + "\n").encode("latin-1"))
            add("c-double", "twice the points (POINTS unchanged)", (head + "\n".join(rows + rows) + "\n").encode("latin-1"))
            add("c-2cols", "rows with two values", (head + "\n".join(" ".join(r.split()[:2]) for r in rows) + "\n").encode("latin-1"))
            add("c-4cols", "rows with four values", (head + "\n".join(r + " 1" for r in rows) + "\n").encode("latin-1"))
            add("c-crlf", "CRLF line endings", (head + body).replace("\n", "\r\n").encode("latin-1"))
            add("c-far", "one point at 1e6 m", (head + "\n".join(["1000000 1000000 1000000"] + rows[1:]) + "\n").encode("latin-1"))
            add("header-only", "header, no points", head.encode("latin-1"))
            big = re.sub(r"(?m)^(POINTS|WIDTH) .*$", lambda m: m.group(1) + " 2000000", head)
            add("c-many", "2,000,000 points spread over the volume", (big + "".join(
                "%.3f %.3f %.3f\n" % ((i * 7919 % 10007) / 1000.7, (i * 104729 % 10009) / 1000.9, (i % 1000) / 100.0)
                for i in range(2000000))).encode("latin-1"))
            add("as-bt", "a .pcd's content named .bt (octomap: key)", data, fname="map.bt",
                prob_text=re.sub(r"point_cloud: \{file: [^,]+, resolution_m: ([\d.]+)\}", "octomap: %s/map.bt" % CASE, problem))
        else:   # .bt
            for field, vals in (("size", (("zero", "0"), ("m1", "-1"), ("1e18", "1e18"), ("abc", "abc"), ("x10", None))),
                                ("res", (("zero", "0"), ("m1", "-1"), ("1e18", "1e18"), ("abc", "abc"), ("nan", "nan"), ("1em9", "1e-9")))):
                m = re.search(r"(?m)^%s (\S+)$" % field, head)
                if not m:
                    continue
                for vn, vv in vals:
                    if vv is None:
                        vv = str(int(m.group(1)) * 10)
                    add("h-%s-%s" % (field, vn), "header %s %s -> %s" % (field, m.group(1), vv),
                        (head[:m.start(1)] + vv + head[m.end(1):] + body).encode("latin-1"))
            for vn, vv in (("nope", "Nope"), ("color", "ColorOcTree"), ("stamped", "OcTreeStamped"), ("empty", "")):
                add("h-id-%s" % vn, "header id %s" % vv, (re.sub(r"(?m)^id .*$", "id " + vv, head) + body).encode("latin-1"))
            for field in ("id", "size", "res", "data"):
                add("hdel-%s" % field, "header line %s deleted" % field,
                    (re.sub(r"(?m)^%s( .*)?\n" % field, "", head, count=1) + body).encode("latin-1"))
            add("header-only", "header, no data", head.encode("latin-1"))
            add("body-ff", "every data byte 0xff", head.encode("latin-1") + b"\xff" * (L - hdr))
            add("body-doubled", "data twice", data + data[hdr:])
            add("as-ot", "the .bt content named .ot", data, fname="map.ot", prob_text=problem.replace(CASE + "/map.bt", CASE + "/map.ot"))
            add("ot-text", "a text file named .ot", b"hello\n", fname="map.ot", prob_text=problem.replace(CASE + "/map.bt", CASE + "/map.ot"))
            add("ot-header", "an .ot header over .bt data", b"# Octomap OcTree file\n" + data[data.find(b"id "):],
                fname="map.ot", prob_text=problem.replace(CASE + "/map.bt", CASE + "/map.ot"))
            pcd = (CFG / "worlds" / "pillars.pcd").read_bytes()
            add("as-pcd", "a .bt's content named .pcd (point_cloud: key)", data, fname="map.pcd",
                prob_text=problem.replace("octomap: %s/map.bt" % CASE, "point_cloud: {file: %s/map.pcd, resolution_m: 0.2}" % CASE))
            add("pcd-in-bt", "a .pcd's content named .bt", pcd)


SPECIALS = [("devzero", "/dev/zero"), ("devnull", "/dev/null"), ("fifo", CASE + "/fifo.yaml"),
            ("dir", CASE + "/adir.yaml"), ("missing", CASE + "/missing.yaml"), ("empty", CASE + "/empty.yaml"),
            ("sparse", CASE + "/sparse.yaml")]


def special_files(tag):
    return {"fifo": {"fifo.yaml": ("fifo",)}, "dir": {"adir.yaml": ("dir",)}, "empty": {"empty.yaml": ""},
            "sparse": {"sparse.yaml": ("sparse", 200 * 1024 * 1024)}}.get(tag, {})


def gen_special(cases):
    fam = "special_files"
    boxes = str(CFG / "problems" / "boxes.yaml")
    mission = short_mission("line_x")
    slots = [
        ("problem", "plan PATH", lambda x: (plan_argv(x), {})),
        ("registry", "plan boxes.yaml --planners PATH", lambda x: (plan_argv(boxes, "--planners", x), {})),
        ("registry-list", "planners --planners PATH", lambda x: ([MAV, "planners", "--planners", x], {})),
        ("mission", "fly PATH", lambda x: (fly_argv(x), {})),
        ("world", "problem world: PATH", lambda x: (plan_argv(CASE + "/problem.yaml"),
                                                    {"problem.yaml": "world: %s\nrobot: {shape: sphere, radius_m: 0.3}\nstart: [1, 5, 5]\ngoal: [9, 5, 5]\n" % x})),
        ("octomap", "problem world.octomap: PATH", lambda x: (plan_argv(CASE + "/problem.yaml"), {"problem.yaml":
            "world: {bounds: {min: [0, 0, 0], max: [10, 10, 10]}, resolution_m: 0.2, octomap: %s}\nrobot: {shape: sphere, radius_m: 0.3}\nstart: [2, 5, 5]\ngoal: [8, 5, 5]\n" % x})),
        ("pcd", "problem world.point_cloud.file: PATH", lambda x: (plan_argv(CASE + "/problem.yaml"), {"problem.yaml":
            "world: {bounds: {min: [0, 0, 0], max: [10, 10, 10]}, resolution_m: 0.25, point_cloud: {file: %s, resolution_m: 0.25}}\nrobot: {shape: sphere, radius_m: 0.3}\nstart: [1, 5, 3]\ngoal: [9, 5, 3]\n" % x})),
        ("sim-world", "mission drone.params.world_file: PATH", lambda x: (fly_argv(CASE + "/mission.yaml"),
                                                                           {"mission.yaml": sub1(mission, r"world_file: [^,}]+", "world_file: " + x)})),
        ("perception", "mission perception: PATH", lambda x: (fly_argv(CASE + "/mission.yaml"),
                                                               {"mission.yaml": sub1(mission, r"^perception: .*$", "perception: " + x)})),
        ("waypoints-csv", "mission waypoints: {csv: PATH}", lambda x: (fly_argv(CASE + "/mission.yaml"),
                                                                        {"mission.yaml": sub1(mission, r"^waypoints: .*$", "waypoints: {csv: %s}" % x)})),
        ("mission-registry", "mission planners: PATH", lambda x: (fly_argv(CASE + "/mission.yaml"), {"mission.yaml": mission + "planners: %s\n" % x})),
        ("bench", "bench PATH", lambda x: (bench_argv(x), {})),
        ("bench-world", "bench worlds: [PATH]", lambda x: (bench_argv(CASE + "/bench.yaml"), {"bench.yaml":
            "name: t\nkind: planning\nplanners: [rrtconnect]\nworlds: [%s]\nruns: 1\ntime_limit_s: 0.2\n" % x})),
        ("plugin-check", "plugins --check PATH", lambda x: ([MAV, "plugins", "--check", x], {})),
    ]
    for slot, what, make in slots:
        for tag, path in SPECIALS:
            argv, files = make(path)
            files = dict(files)
            files.update(special_files(tag))
            cases.append(Case("special_files-%s-%s" % (slot, tag), fam, "%s, PATH = %s" % (what, path.replace(CASE + "/", "")),
                              argv, files, timeout_cap=15 if tag == "fifo" else None,
                              bench=argv[1] == "bench"))


def plugin_dir_of(mavplan):
    return Path(mavplan).resolve().parent.parent / "lib" / "mavplan" / "plugins"


def gen_plugins(cases, mavplan):
    fam = "plugins"
    boxes = str(CFG / "problems" / "boxes.yaml")
    pdir = plugin_dir_of(mavplan)
    libs = sorted(p.name for p in pdir.glob("*.so")) if pdir.is_dir() else []
    if not libs:
        print("bad_inputs: no plugins in %s: family 9's truncated copies skipped" % pdir, file=sys.stderr)
    env = {"MAVPLAN_PLUGIN_PATH": CASE + "/plugins"}

    def add(tag, what, files, check=None, envv=None, cmds=("plugins", "plan", "check")):
        for c in cmds:
            if c == "plugins":
                argv = [MAV, "plugins"]
            elif c == "plan":
                argv = plan_argv(boxes)
            elif c == "check":
                if check is None:
                    continue
                argv = [MAV, "plugins", "--check", check]
            cases.append(Case("plugins-%s-%s" % (tag, c), fam, "%s; mavplan %s" % (what, " ".join(argv[1:3]) if c != "plan" else "plan boxes.yaml"),
                              argv, files, env=envv or env, timeout_cap=15 if "fifo" in tag else None))

    for lib in libs:
        src = str(pdir / lib)
        size = (pdir / lib).stat().st_size
        for frac_tag, n in (("64", 64), ("1k", 1024), ("half", size // 2), ("m1", size - 1)):
            for naming, fname in (("shadow", lib), ("renamed", "libzz_trunc.so")):
                short = lib[len("libmavplan_"):-3] if lib.startswith("libmavplan_") else lib[:-3]
                add("trunc-%s-%s-%s" % (short, frac_tag, naming),
                    "MAVPLAN_PLUGIN_PATH holds %s truncated to %d of %d bytes as %s" % (lib, n, size, fname),
                    {"plugins/" + fname: ("copytrunc", src, n)}, check=CASE + "/plugins/" + fname)
    for n in (16, 4096, 200000):
        rb = random.Random("junk%d" % n).randbytes(n)
        add("random%d" % n, "MAVPLAN_PLUGIN_PATH holds %d random bytes as libjunk.so" % n, {"plugins/libjunk.so": rb},
            check=CASE + "/plugins/libjunk.so")
        add("random%d-shadow" % n, "%d random bytes as libmavplan_ompl_planners.so (shadows the real one)" % n,
            {"plugins/libmavplan_ompl_planners.so": rb}, check=CASE + "/plugins/libmavplan_ompl_planners.so")
    elf_junk = b"\x7fELF\x02\x01\x01" + b"\x00" * 9 + random.Random("elfjunk").randbytes(4000)
    add("elf-header-junk", "an ELF magic followed by random bytes as libelfjunk.so", {"plugins/libelfjunk.so": elf_junk},
        check=CASE + "/plugins/libelfjunk.so")
    add("text", "a text file named libtext.so", {"plugins/libtext.so": "this is not a library\n"}, check=CASE + "/plugins/libtext.so")
    add("ldscript", "a GNU ld script named libscript.so", {"plugins/libscript.so": "/* GNU ld script */\nINPUT(libm.so.6)\n"},
        check=CASE + "/plugins/libscript.so")
    add("empty", "an empty libempty.so", {"plugins/libempty.so": b""}, check=CASE + "/plugins/libempty.so")
    add("dir", "a directory named libdir.so", {"plugins/libdir.so": ("dir",)}, check=CASE + "/plugins/libdir.so")
    add("fifo", "a FIFO named libfifo.so", {"plugins/libfifo.so": ("fifo",)}, check=CASE + "/plugins/libfifo.so")
    add("symlink-dangling", "a dangling symlink libdangle.so", {"plugins/libdangle.so": ("symlink", "/nonexistent/lib.so")},
        check=CASE + "/plugins/libdangle.so")
    add("symlink-loop", "a symlink loop libloop.so", {"plugins/libloop.so": ("symlink", "libloop.so")}, check=CASE + "/plugins/libloop.so")
    add("symlink-devzero", "libzero.so -> /dev/zero", {"plugins/libzero.so": ("symlink", "/dev/zero")}, check=CASE + "/plugins/libzero.so")
    add("unreadable", "a plugin copy with mode 000", {"plugins/libnoperm.so": ("copymode", str(pdir / libs[0]) if libs else "/dev/null", 0)},
        check=CASE + "/plugins/libnoperm.so")
    for lib in ("libm.so.6", "libz.so.1"):
        for d in ("/lib/x86_64-linux-gnu", "/usr/lib/x86_64-linux-gnu"):
            if os.path.exists(os.path.join(d, lib)):
                add("foreign-" + lib.split(".")[0], "a non-plugin system library (%s) as libforeign.so" % lib,
                    {"plugins/libforeign.so": ("copytrunc", os.path.join(d, lib), -1)}, check=CASE + "/plugins/libforeign.so")
                break
    fw = Path(mavplan).resolve().parent.parent / "lib" / "libmavplan_framework.so"
    add("framework-copy", "a copy of libmavplan_framework.so in the plugin folder", {"plugins/libfw.so": ("copytrunc", str(fw), -1)},
        check=CASE + "/plugins/libfw.so")
    if libs:
        add("duplicate", "a second copy of %s under another name (every type offered twice)" % libs[-1],
            {"plugins/libzz_copy.so": ("copytrunc", str(pdir / libs[-1]), -1)})
        add("duplicate-planners", "a second copy of libmavplan_ompl_planners.so under another name",
            {"plugins/libzz_copy.so": ("copytrunc", str(pdir / "libmavplan_ompl_planners.so"), -1)})
    for tag, value in (("colons", "::::"), ("missing", "/nonexistent/a:/nonexistent/b"), ("devnull", "/dev/null"),
                       ("file", str(CFG / "planners.yaml")), ("long", "/x" * 50000), ("newline", "/tmp\n/dev"),
                       ("root", "/"), ("relative", "plugins"), ("self-loop", CASE + "/plugins:" + CASE + "/plugins")):
        add("env-" + tag, "MAVPLAN_PLUGIN_PATH=%s" % (value if len(value) < 60 else value[:20] + "... (%d chars)" % len(value)),
            {"plugins/README": "x\n"}, envv={"MAVPLAN_PLUGIN_PATH": value}, cmds=("plugins", "plan"))
    add("plugin-path-opt-junk", "plugins --plugin-path DIR with random bytes as libjunk.so",
        {"plugins/libjunk.so": random.Random("junk-opt").randbytes(4096)}, envv={"MAVPLAN_PLUGIN_PATH": ""}, cmds=())
    cases.append(Case("plugins-plugin-path-opt-junk-plugins", fam, "mavplan plugins --plugin-path DIR (DIR holds random bytes as libjunk.so)",
                      [MAV, "plugins", "--plugin-path", CASE + "/plugins"], {"plugins/libjunk.so": random.Random("junk-opt").randbytes(4096)}))
    cases.append(Case("plugins-plugin-path-opt-devzero", fam, "mavplan plugins --plugin-path /dev/zero",
                      [MAV, "plugins", "--plugin-path", "/dev/zero"]))


def gen_cli(cases):
    fam = "cli"
    boxes = str(CFG / "problems" / "boxes.yaml")
    bench = "name: t\nkind: planning\nplanners: [rrtconnect]\nworlds: [%s]\nruns: 2\ntime_limit_s: 0.2\n" % boxes

    def add(tag, argv, files=None, bench_=False):
        cases.append(Case("cli-" + tag, fam, "mavplan " + " ".join(a.replace(CASE + "/", "").replace(str(SRC) + "/", "")
                                                                  if len(a) < 80 else a[:40] + "..." for a in argv[1:]),
                          argv, files, bench=bench_))

    for tag, v in (("nan", "nan"), ("inf", "inf"), ("m1", "-1"), ("zero", "0"), ("1e308", "1e308"), ("abc", "abc"),
                   ("empty", ""), ("1em9", "1e-9")):
        add("plan-time-limit-" + tag, [MAV, "plan", boxes, "--time-limit", v])
    for tag, v in (("m1", "-1"), ("huge", "1e30"), ("abc", "abc"), ("2p64", "18446744073709551616"), ("frac", "0.5")):
        add("plan-seed-" + tag, [MAV, "plan", boxes, "--time-limit", "0.2", "--seed", v])
    for tag, v in (("empty", ""), ("unknown", "nope"), ("sampler-id", "ellipsoid"), ("long", "x" * 100000)):
        add("plan-planner-" + tag, [MAV, "plan", boxes, "--time-limit", "0.2", "--planner", v])
    add("plan-no-file", [MAV, "plan"])
    add("plan-two-files", [MAV, "plan", boxes, boxes])
    add("plan-unknown-option", [MAV, "plan", boxes, "--bogus"])
    add("unknown-subcommand", [MAV, "bogus"])
    for tag, v in (("zero", "0"), ("m1", "-1"), ("huge", "1000000000"), ("abc", "abc")):
        add("bench-jobs-" + tag, [MAV, "bench", CASE + "/bench.yaml", "--out", CASE + "/out", "--jobs", v], {"bench.yaml": bench}, True)
    for tag, v in (("0of1", "0/1"), ("2of1", "2/1"), ("1of0", "1/0"), ("abc", "abc"), ("neg", "-1/2"), ("huge", "1/99999999999999999999")):
        add("bench-shard-" + tag, [MAV, "bench", CASE + "/bench.yaml", "--out", CASE + "/out", "--jobs", "1", "--shard", v],
            {"bench.yaml": bench}, True)
    for tag, v in (("zero", "0"), ("m1", "-1"), ("huge", "1e18"), ("abc", "abc")):
        add("bench-runs-" + tag, [MAV, "bench", CASE + "/bench.yaml", "--out", CASE + "/out", "--jobs", "1", "--runs", v],
            {"bench.yaml": bench}, True)
    add("bench-out-devnull", [MAV, "bench", CASE + "/bench.yaml", "--out", "/dev/null", "--jobs", "1"], {"bench.yaml": bench}, True)
    add("bench-out-file", [MAV, "bench", CASE + "/bench.yaml", "--out", CASE + "/bench.yaml", "--jobs", "1"], {"bench.yaml": bench}, True)
    add("bench-resume-empty", [MAV, "bench", CASE + "/bench.yaml", "--out", CASE + "/out", "--jobs", "1", "--resume"],
        {"bench.yaml": bench, "out/runs.jsonl": "{not json\n", "out/manifest.json": "[]\n"}, True)
    add("bench-merge-junk", [MAV, "bench", "merge", CASE + "/a", CASE + "/b", "--out", CASE + "/out"],
        {"a/manifest.json": "{}\n", "a/runs.jsonl": "garbage\n", "b/manifest.json": "\x00\x01", "b/runs.jsonl": ""}, True)
    add("bench-merge-empty-dirs", [MAV, "bench", "merge", CASE + "/a", CASE + "/a", "--out", CASE + "/out"], {"a/x": ""}, True)
    mission = short_mission("line_x")
    for tag, extra in (("seed-m1", ["--seed", "-1"]), ("seed-abc", ["--seed", "abc"]), ("planner-unknown", ["--planner", "nope"]),
                       ("map-unknown", ["--map", "nope"]), ("map-sampler", ["--map", "mavplan::EllipsoidSampler"])):
        add("fly-" + tag, fly_argv(CASE + "/mission.yaml") + extra, {"mission.yaml": mission})
    for tag, out in (("devnull", "/dev/null"), ("proc", "/proc/nope"), ("file", CASE + "/mission.yaml")):
        add("fly-out-" + tag, [MAV, "fly", CASE + "/mission.yaml", "--speed", "50", "--quiet", "--out", out], {"mission.yaml": mission})
    for kind in ("boxes", "forest"):
        for tag, extra in (("seed-abc", ["--seed", "abc"]), ("seed-m1", ["--seed", "-1"]), ("count-m1", ["--count", "-1"]),
                           ("count-zero", ["--count", "0"]), ("count-huge", ["--count", "1000000000"]),
                           ("count-nan", ["--count", "nan"])):
            argv = [MAV, "generate", kind] + (extra if "seed" in tag else ["--seed", "1"] + extra) + ["--out", CASE + "/g.yaml"]
            add("generate-%s-%s" % (kind, tag), argv)
    add("generate-unknown", [MAV, "generate", "mars", "--seed", "1"])
    add("generate-out-dir", [MAV, "generate", "boxes", "--seed", "1", "--out", "/"])
    add("settings-unknown", [MAV, "settings", "nope"])
    add("planners-unknown-opt", [MAV, "planners", "--bogus"])


def generate(mavplan):
    cases = []
    gen_problems(cases)
    gen_registry(cases)
    gen_missions(cases)
    gen_perception(cases)
    gen_sim_worlds(cases)
    gen_bench(cases)
    gen_maps(cases)
    gen_special(cases)
    gen_plugins(cases, mavplan)
    gen_cli(cases)
    seen = set()
    for i, c in enumerate(cases):
        if c.id in seen:
            raise RuntimeError("generator: duplicate id " + c.id)
        seen.add(c.id)
        c.index = i
    return cases


# --------------------------------------------------------------------------------------------
# running


def subst(s, case_dir, mavplan):
    return s.replace(CASE, case_dir).replace(MAV, mavplan)


def materialize(case, case_dir, mavplan):
    if os.path.lexists(case_dir):
        shutil.rmtree(case_dir, ignore_errors=True)
    os.makedirs(case_dir)
    for name, content in case.files.items():
        path = os.path.join(case_dir, name)
        os.makedirs(os.path.dirname(path), exist_ok=True)
        if isinstance(content, tuple):
            kind = content[0]
            if kind == "fifo":
                os.mkfifo(path)
            elif kind == "dir":
                os.makedirs(path, exist_ok=True)
            elif kind == "sparse":
                with open(path, "wb") as f:
                    f.truncate(content[1])
            elif kind == "symlink":
                os.symlink(content[1], path)
            elif kind in ("copytrunc", "copymode"):
                with open(content[1], "rb") as f:
                    data = f.read()
                if kind == "copytrunc" and content[2] >= 0:
                    data = data[:content[2]]
                with open(path, "wb") as f:
                    f.write(data)
                if kind == "copymode":
                    os.chmod(path, content[2])
            continue
        if isinstance(content, str):
            content = subst(content, case_dir, mavplan).encode("utf-8", "surrogateescape")
        with open(path, "wb") as f:
            f.write(content)


def shq(s):
    if "\n" in s or "\0" in s:
        return "$'" + s.replace("\\", "\\\\").replace("'", "\\'").replace("\n", "\\n") + "'"
    return shlex.quote(s)


def command_line(case, case_dir, mavplan):
    argv = [subst(a, case_dir, mavplan) for a in case.argv]
    envs = ["%s=%s" % (k, shq(subst(v, case_dir, mavplan))) for k, v in case.env.items()]
    cmd = " ".join(envs + [shq(a) for a in argv])
    if len(cmd) > 2000:
        cmd = cmd[:2000] + "...(truncated)"
    return "cd %s && %s" % (shlex.quote(case_dir), cmd)


CRASH_TEXT = ["terminate called", "Assertion", "AddressSanitizer", "runtime error:", "stack smashing",
              "double free", "malloc(): ", "free(): ", "LeakSanitizer", "ThreadSanitizer"]
RAW_LIB = ["bad conversion", "yaml-cpp", "invalid node", "operator[] call on a scalar", "bad file",
           "key not found", "std::", "basic_string", "bad_alloc", "stoi", "stod", "stof", "stol", "stoul",
           "vector::", "map::at", "bad_function_call", "bad_optional_access", "bad_variant_access",
           "bad_any_cast", "Unknown error", "Success"]
NAMES_FILE = re.compile(r"\S+\.(ya?ml|bt|ot|pcd|so|csv|dat|bz2)\b|:\d+:\d+|/dev/|/proc/")
CRASH_RC = {132, 134, 135, 136, 139}


def classify(rc, timed_out, stderr_text, case):
    lines = [l.strip() for l in stderr_text.splitlines() if l.strip()]
    first = lines[0] if lines else ""
    err = next((l for l in lines if l.startswith("mavplan: error:")), None)
    crash_line = next((l for l in lines if any(p in l for p in CRASH_TEXT)), None)
    key = err or crash_line or next((l for l in lines if "error" in l.lower()), first)
    if timed_out:
        return "hang", first, key
    if rc < 0 or rc in CRASH_RC or crash_line:
        if crash_line:
            key = crash_line
        elif rc < 0:
            try:
                key = "killed by signal %d (%s)%s" % (-rc, signal.Signals(-rc).name, "; " + key if key else "")
            except ValueError:
                key = "killed by signal %d" % -rc
        else:
            key = "exit %d%s" % (rc, "; " + key if key else "")
        return "crash", first, key
    if rc not in (0, 1, 2):
        return "unclear", first, "exit %d%s" % (rc, "; " + key if key else "")
    if rc == 2 and err is None:
        return "unclear", first, key
    if err is not None and any(p in err for p in RAW_LIB) and not NAMES_FILE.search(err[len("mavplan: error:"):]):
        return "unclear", first, err
    return "ok", first, key


def bench_children(case_dir):
    """A run recorded as crashed in the bench's results.csv, or None."""
    path = os.path.join(case_dir, "out", "results.csv")
    if not os.path.isfile(path):
        return None
    try:
        with open(path, newline="", errors="replace") as f:
            for row in csv.DictReader(f):
                why = row.get("failure") or ""
                if "crashed: signal" in why or any(p in why for p in CRASH_TEXT):
                    return "bench run %s: %s" % (row.get("index", "?"), why[:300])
    except (OSError, csv.Error):
        return None
    return None


def sweep_marked(marker):
    """SIGKILL, by pid, every process still carrying this case's environment marker."""
    me = os.getpid()
    needle = marker.encode()
    for d in os.listdir("/proc"):
        if not d.isdigit() or int(d) == me:
            continue
        try:
            with open("/proc/%s/environ" % d, "rb") as f:
                env = f.read()
        except OSError:
            continue
        if needle in env.split(b"\0"):
            try:
                os.kill(int(d), signal.SIGKILL)
            except OSError:
                pass


def run_case(case, out_dir, mavplan, timeout):
    case_dir = os.path.join(out_dir, "cases", case.id)
    cmd = command_line(case, case_dir, mavplan)
    try:
        materialize(case, case_dir, mavplan)
    except OSError as e:
        return dict(id=case.id, family=case.family, cls="unclear", exit="setup", seconds=0.0, desc=case.desc,
                    command=cmd, first="", key="harness could not write the case's files: %s" % e)
    argv = [subst(a, case_dir, mavplan) for a in case.argv]
    marker = "BAD_INPUTS_CASE=%d:%s" % (os.getpid(), case.id)
    env = dict(os.environ)
    for k, v in case.env.items():
        env[k] = subst(v, case_dir, mavplan)
    env["BAD_INPUTS_CASE"] = marker.split("=", 1)[1]
    limit = min(timeout, case.timeout_cap) if case.timeout_cap else timeout
    t0 = time.monotonic()
    timed_out = False
    with open(os.path.join(case_dir, "stdout.txt"), "wb") as so, open(os.path.join(case_dir, "stderr.txt"), "wb") as se:
        try:
            p = subprocess.Popen(argv, cwd=case_dir, env=env, stdin=subprocess.DEVNULL, stdout=so, stderr=se,
                                 start_new_session=True)
        except OSError as e:
            return dict(id=case.id, family=case.family, cls="unclear", exit="spawn", seconds=0.0, desc=case.desc,
                        command=cmd, first="", key="could not start: %s" % e)
        try:
            rc = p.wait(timeout=limit)
        except subprocess.TimeoutExpired:
            timed_out = True
            try:
                os.killpg(p.pid, signal.SIGTERM)
            except OSError:
                pass
            try:
                rc = p.wait(timeout=3)
            except subprocess.TimeoutExpired:
                try:
                    os.killpg(p.pid, signal.SIGKILL)
                except OSError:
                    pass
                rc = p.wait()
    seconds = time.monotonic() - t0
    try:
        os.killpg(p.pid, signal.SIGKILL)   # anything the case left in its group
    except OSError:
        pass
    if timed_out or case.bench:
        sweep_marked(marker)               # bench children run in process groups of their own
    with open(os.path.join(case_dir, "stderr.txt"), "rb") as f:
        stderr_text = f.read(1 << 20).decode("utf-8", "replace")
    cls, first, key = classify(rc, timed_out, stderr_text, case)
    if cls in ("ok", "unclear") and case.bench and case.check_children:
        child = bench_children(case_dir)
        if child:
            cls, key = "crash", child
    if cls == "ok":   # keep the disk small: outputs, plugin copies and big inputs of ok cases go
        for name in os.listdir(case_dir):
            path = os.path.join(case_dir, name)
            if name in ("out", "plugins") and os.path.isdir(path) and not os.path.islink(path):
                shutil.rmtree(path, ignore_errors=True)
            elif os.path.isfile(path) and not os.path.islink(path) and os.path.getsize(path) > (1 << 20):
                os.unlink(path)
    return dict(id=case.id, family=case.family, cls=cls, exit=("timeout" if timed_out else rc),
                seconds=round(seconds, 2), desc=case.desc, command=cmd, first=first[:300], key=(key or "")[:400])


CLASSES = ["ok", "unclear", "crash", "hang"]


def normalize(msg, out_dir):
    msg = msg.replace(out_dir, "DIR")
    msg = re.sub(r"(?<![\w.])(?:DIR)?/[^\s:'\",)]+", "PATH", msg)
    msg = re.sub(r"\d+(\.\d+)?([eE][-+]?\d+)?", "N", msg)
    msg = re.sub(r"'[^']*'", "'…'", msg)
    return msg[:200]


def write_outputs(results, cases, out_dir, args, elapsed, complete):
    order = {c.id: c.index for c in cases}
    rows = sorted(results, key=lambda r: order[r["id"]])
    with open(os.path.join(out_dir, "results.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["id", "class", "exit", "seconds", "description", "command", "first_stderr_line", "key_line"])
        for r in rows:
            w.writerow([r["id"], r["cls"], r["exit"], r["seconds"], r["desc"], r["command"], r["first"], r["key"]])
    tally = collections.defaultdict(collections.Counter)
    for r in rows:
        tally[r["family"]][r["cls"]] += 1
    md = ["# bad_inputs: hostile inputs against mavplan", "",
          "- binary: `%s`" % args.mavplan, "- command: `%s`" % " ".join(shlex.quote(a) for a in sys.argv),
          "- cases: %d%s, wall time %.0f s, --jobs %d, --timeout %g s" % (
              len(rows), "" if complete else " (INCOMPLETE)", elapsed, args.jobs, args.timeout),
          "- classes: ok (exit 0/1, or 2 with `mavplan: error:`), unclear (exit 2 without it, other exits, "
          "or a raw library message naming no file), crash (signal, 132/134/135/136/139, terminate/assert/"
          "sanitizer text, a crashed bench run), hang (past the timeout)", "",
          "## Tally", "", "| family | " + " | ".join(CLASSES) + " | total |",
          "| --- | " + " | ".join("---:" for _ in CLASSES) + " | ---: |"]
    for fam in FAMILIES:
        if fam in tally:
            t = tally[fam]
            md.append("| %s | %s | %d |" % (fam, " | ".join(str(t[c]) for c in CLASSES), sum(t.values())))
    tot = collections.Counter()
    for t in tally.values():
        tot.update(t)
    md.append("| **all** | %s | %d |" % (" | ".join(str(tot[c]) for c in CLASSES), sum(tot.values())))
    bad = [r for r in rows if r["cls"] != "ok"]
    rank = {"crash": 0, "hang": 1, "unclear": 2}
    md += ["", "## Distinct non-ok messages", "",
           "Key lines with numbers, quoted values and case paths blanked; most severe first.", "",
           "| class | cases | message | example |", "| --- | ---: | --- | --- |"]
    groups = collections.OrderedDict()
    for r in sorted(bad, key=lambda r: (rank[r["cls"]], order[r["id"]])):
        k = (r["cls"], normalize(r["key"], out_dir))
        groups.setdefault(k, []).append(r)
    for (cls, msg), rs in sorted(groups.items(), key=lambda kv: (rank[kv[0][0]], -len(kv[1]))):
        md.append("| %s | %d | `%s` | %s |" % (cls, len(rs), msg.replace("|", "\\|").replace("`", "'"), rs[0]["id"]))
    md += ["", "## Every non-ok case", ""]
    for r in sorted(bad, key=lambda r: (rank[r["cls"]], order[r["id"]])):
        md += ["### %s: %s (exit %s, %.2f s)" % (r["cls"], r["id"], r["exit"], r["seconds"]), "",
               "- %s" % r["desc"], "- stderr: `%s`" % r["key"].replace("`", "'"), "", "```sh", r["command"], "```", ""]
    with open(os.path.join(out_dir, "summary.md"), "w") as f:
        f.write("\n".join(md) + "\n")


def select(cases, args):
    out = cases
    if args.only:
        wanted = [w.strip() for w in args.only.split(",") if w.strip()]
        fams = set()
        globs = []
        for w in wanted:
            if w.isdigit() and 1 <= int(w) <= len(FAMILIES):
                fams.add(FAMILIES[int(w) - 1])
            elif w in FAMILIES:
                fams.add(w)
            else:
                globs.append(w)
        out = [c for c in out if c.family in fams or any(fnmatch.fnmatchcase(c.id, g) for g in globs)]
    if args.shard:
        m = re.fullmatch(r"(\d+)/(\d+)", args.shard)
        if not m or not 1 <= int(m.group(1)) <= int(m.group(2)):
            sys.exit("bad_inputs: --shard wants I/N with 1 <= I <= N")
        i, n = int(m.group(1)), int(m.group(2))
        out = [c for c in out if c.index % n == i - 1]
    return out


def main():
    ap = argparse.ArgumentParser(description="hostile-user campaign against the mavplan CLI (see the header comment)")
    ap.add_argument("--mavplan", default=str(SRC / "build" / "bin" / "mavplan"))
    ap.add_argument("--out", default="/tmp/bad_inputs")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--timeout", type=float, default=60.0)
    ap.add_argument("--shard")
    ap.add_argument("--only", help="families (%s, or 1-%d) or case-id globs, comma-separated" % (", ".join(FAMILIES), len(FAMILIES)))
    ap.add_argument("--list", action="store_true")
    args = ap.parse_args()
    args.mavplan = os.path.abspath(args.mavplan)
    args.out = os.path.abspath(args.out)
    cases = select(generate(args.mavplan), args)
    if args.list:
        for c in cases:
            print("\t".join([c.id, c.family, c.desc, command_line(c, os.path.join(args.out, "cases", c.id), args.mavplan)]))
        print("%d cases" % len(cases), file=sys.stderr)
        return 0
    if not os.access(args.mavplan, os.X_OK):
        sys.exit("bad_inputs: %s is not an executable" % args.mavplan)
    os.makedirs(os.path.join(args.out, "cases"), exist_ok=True)
    # Inherited by every case: a soft 4 GiB address-space cap, no core files.
    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    cap = 4 << 30
    if soft == resource.RLIM_INFINITY or soft > cap:
        resource.setrlimit(resource.RLIMIT_AS, (cap, hard))
    resource.setrlimit(resource.RLIMIT_CORE, (0, resource.getrlimit(resource.RLIMIT_CORE)[1]))

    total = len(cases)
    results, counts = [], collections.Counter()
    lock = threading.Lock()
    t0 = time.monotonic()
    print("bad_inputs: %d cases, %d jobs, timeout %g s -> %s" % (total, args.jobs, args.timeout, args.out), file=sys.stderr)
    last_write = [time.monotonic()]

    def progress(r):
        with lock:
            results.append(r)
            counts[r["cls"]] += 1
            n = len(results)
            el = time.monotonic() - t0
            if r["cls"] != "ok":
                print("  %s %s (exit %s): %s" % (r["cls"].upper(), r["id"], r["exit"], r["key"][:160]), file=sys.stderr)
            if n % 50 == 0 or n == total or r["cls"] != "ok":
                eta = el / n * (total - n)
                print("[%d/%d] %s  %.0f s elapsed, ~%.0f s left" % (
                    n, total, " ".join("%s=%d" % (c, counts[c]) for c in CLASSES), el, eta), file=sys.stderr)
            if time.monotonic() - last_write[0] > 60:
                last_write[0] = time.monotonic()
                write_outputs(list(results), cases, args.out, args, el, False)

    interrupted = False
    pool = concurrent.futures.ThreadPoolExecutor(max_workers=max(1, args.jobs))
    try:
        futs = [pool.submit(run_case, c, args.out, args.mavplan, args.timeout) for c in cases]
        for fut in concurrent.futures.as_completed(futs):
            progress(fut.result())
    except KeyboardInterrupt:
        interrupted = True
        print("bad_inputs: interrupted; writing what finished", file=sys.stderr)
        for f in futs:
            f.cancel()
    pool.shutdown(wait=not interrupted, cancel_futures=True)
    elapsed = time.monotonic() - t0
    write_outputs(results, cases, args.out, args, elapsed, not interrupted and len(results) == total)
    print("bad_inputs: %d cases in %.0f s: %s; %s/summary.md" % (
        len(results), elapsed, " ".join("%s=%d" % (c, counts[c]) for c in CLASSES), args.out), file=sys.stderr)
    return 1 if counts["crash"] or counts["hang"] or interrupted else 0


if __name__ == "__main__":
    sys.exit(main())
