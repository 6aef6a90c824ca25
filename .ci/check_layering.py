#!/usr/bin/env python3
"""Layering rule: algorithm libraries are ROS-free. Every workspace package outside nodes/
(other than the message crate) must not depend, even transitively, on ros2-client, rustdds
or tokio. Reads `cargo metadata`; exits 1 and names the offending path on a violation.
`--self-test` checks the checker on a synthetic workspace with one violation."""
import json
import subprocess
import sys
from pathlib import Path

FORBIDDEN = {"ros2-client", "rustdds", "tokio"}
# Second rule: these libraries depend on neither the simulator nor the command-line crates
# (their benches live in bench/, their simulator runs behind an optional `scenario` feature).
# Checked on the declared, non-optional normal dependencies, transitively through workspace
# packages (the resolve unifies features across the workspace, so it cannot tell).
SIM_FREE = {"multibot-core", "multibot-files", "multibot-game", "multibot-rtls", "multibot-coop-pf",
            "multibot-localizer", "multibot-learning", "multibot-slam", "multibot-explore",
            "multibot-control"}
NOT_IN_SIM_FREE = {"multibot-sim", "clap", "anyhow"}
ROS_SIDE = {"multibot-msgs"}  # the message mirrors implement ros2-client's Message trait


def check(meta):
    """(checked package names, violation messages)."""
    root = Path(meta["workspace_root"])
    pkgs = {p["id"]: p for p in meta["packages"]}
    nodes = {n["id"]: n for n in meta["resolve"]["nodes"]}

    def normal_deps(pid):
        for d in nodes[pid]["deps"]:
            if any(k["kind"] in (None, "normal") for k in d["dep_kinds"]):
                yield d["pkg"]

    def path_to_forbidden(start):
        stack, seen = [(start, [pkgs[start]["name"]])], {start}
        while stack:
            pid, path = stack.pop()
            for dep in normal_deps(pid):
                name = pkgs[dep]["name"]
                if name in FORBIDDEN:
                    return path + [name]
                if dep not in seen:
                    seen.add(dep)
                    stack.append((dep, path + [name]))
        return None

    checked, bad = [], []
    for pid in meta["workspace_members"]:
        p = pkgs[pid]
        rel = Path(p["manifest_path"]).parent.relative_to(root)
        if rel.parts[:1] == ("nodes",) or p["name"] in ROS_SIDE:
            continue
        checked.append(p["name"])
        chain = path_to_forbidden(pid)
        if chain:
            bad.append(f"{p['name']} ({rel}) depends on {chain[-1]}: {' -> '.join(chain)}")
    return checked, bad


def check_sim_free(meta):
    """Violation messages of the second rule."""
    members = {pid for pid in meta["workspace_members"]}
    by_name = {p["name"]: p for p in meta["packages"] if p["id"] in members}

    def declared(p):
        for d in p.get("dependencies", []):
            if d.get("kind") in (None, "normal") and not d.get("optional", False):
                yield d["name"]

    bad = []
    for name in sorted(SIM_FREE & set(by_name)):
        stack, seen = [(name, [name])], {name}
        while stack:
            cur, path = stack.pop()
            for dep in declared(by_name[cur]):
                if dep in NOT_IN_SIM_FREE:
                    bad.append(f"{name} depends on {dep}: {' -> '.join(path + [dep])}")
                elif dep in by_name and dep not in seen:
                    seen.add(dep)
                    stack.append((dep, path + [dep]))
    return bad


def self_test():
    def pkg(name, path):
        return {"id": name, "name": name, "manifest_path": f"/w/{path}/Cargo.toml"}

    def dep(name, kind=None):
        return {"pkg": name, "dep_kinds": [{"kind": kind}]}
    meta = {
        "workspace_root": "/w",
        "workspace_members": ["algo", "clean", "node", "multibot-msgs"],
        "packages": [pkg("algo", "algo"), pkg("clean", "clean"), pkg("node", "nodes/node"),
                     pkg("multibot-msgs", "msgs"), pkg("helper", "x"), pkg("tokio", "x"), pkg("nalgebra", "x")],
        "resolve": {"nodes": [
            {"id": "algo", "deps": [dep("helper")]}, {"id": "helper", "deps": [dep("tokio")]},
            {"id": "clean", "deps": [dep("nalgebra"), dep("tokio", "dev")]},
            {"id": "node", "deps": [dep("tokio")]}, {"id": "multibot-msgs", "deps": [dep("tokio")]},
            {"id": "tokio", "deps": []}, {"id": "nalgebra", "deps": []}]},
    }
    checked, bad = check(meta)
    assert checked == ["algo", "clean"], checked
    assert bad == ["algo (algo) depends on tokio: algo -> helper -> tokio"], bad

    def member(name, deps):
        return {"id": name, "name": name, "dependencies": [
            {"name": n, "kind": k, "optional": o} for n, k, o in deps]}
    meta2 = {"workspace_members": ["multibot-slam", "multibot-explore", "mid", "multibot-sim"],
             "packages": [member("multibot-slam", [("multibot-sim", None, True),
                                                   ("clap", "dev", False)]),
                          member("multibot-explore", [("mid", None, False)]),
                          member("mid", [("anyhow", None, False)]),
                          member("multibot-sim", [])]}
    assert check_sim_free(meta2) == ["multibot-explore depends on anyhow: multibot-explore -> mid -> anyhow"], \
        check_sim_free(meta2)
    print("layering self-test: ok")


def main():
    if "--self-test" in sys.argv:
        return self_test()
    meta = json.loads(subprocess.run(["cargo", "metadata", "--format-version", "1", "--locked"],
                                     check=True, capture_output=True, text=True).stdout)
    checked, bad = check(meta)
    print(f"layering: {len(checked)} ROS-free libraries checked: {', '.join(checked) or '(none yet)'}")
    bad += check_sim_free(meta)
    print(f"layering: {len(SIM_FREE)} libraries free of the simulator and CLI crates: {', '.join(sorted(SIM_FREE))}")
    if bad:
        print("layering violations:\n  " + "\n  ".join(bad))
        sys.exit(1)


if __name__ == "__main__":
    main()
