#!/usr/bin/python3
"""Builds the project's Dockerfile without a container engine, in chroots.

Where no Docker engine runs, this executes the Dockerfile's stages one after the
other in chroots of a Debian root file system made by debootstrap (standing in for
the FROM image), so that its package lists, build, test suite and runtime checks
are exercised for real. Then, as the image's USER with /data as the working
directory, it runs the ENTRYPOINT on the smoke experiment and the analysis.

    sudo tests/container/dockerfile_chroot.py --base /tmp/ctr/base --work /tmp/ctr

--base: a root file system, e.g. `debootstrap --variant=minbase bookworm DIR`.
The chroots need root, and the Debian archive for apt-get. The script handles
the instructions this project's Dockerfile uses (FROM [AS], ARG, ENV, WORKDIR,
COPY [--from], RUN, USER, ENTRYPOINT, CMD) and refuses any other.
"""
import argparse
import fnmatch
import json
import os
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def instructions(text):
    """(keyword, argument) pairs, continuation lines joined, comments dropped."""
    out, pending = [], ""
    for raw in text.splitlines():
        line = raw.strip()
        if not pending and (not line or line.startswith("#")):
            continue
        if line.startswith("#"):  # a comment inside a continued instruction
            continue
        if line.endswith("\\"):
            pending += line[:-1] + " "
            continue
        line = pending + line
        pending = ""
        keyword, _, rest = line.partition(" ")
        out.append((keyword.upper(), rest.strip()))
    return out


def expand(text, variables):
    for name, value in sorted(variables.items(), key=lambda kv: -len(kv[0])):
        text = text.replace("${" + name + "}", value).replace("$" + name, value)
    return text


def ignored(rel, patterns):
    parts = rel.split("/")
    for p in patterns:
        p = p.rstrip("/")
        if p.startswith("**/"):
            if any(fnmatch.fnmatch(part, p[3:]) for part in parts) or fnmatch.fnmatch(rel, p[3:]):
                return True
        elif fnmatch.fnmatch(parts[0], p) or fnmatch.fnmatch(rel, p):
            return True
    return False


def context_files():
    patterns = [l.strip() for l in (ROOT / ".dockerignore").read_text().splitlines()
                if l.strip() and not l.startswith("#")]
    for dirpath, dirnames, filenames in os.walk(ROOT):
        rel_dir = os.path.relpath(dirpath, ROOT)
        rel_dir = "" if rel_dir == "." else rel_dir
        dirnames[:] = [d for d in dirnames if not ignored(os.path.join(rel_dir, d), patterns)]
        for f in filenames:
            rel = os.path.join(rel_dir, f)
            if not ignored(rel, patterns):
                yield rel


class Stage:
    def __init__(self, root, name):
        self.root, self.name = root, name
        self.env, self.workdir, self.user = {}, "/", None
        self.entrypoint, self.cmd = [], []

    def path(self, p):
        return self.root / p.lstrip("/")

    def run(self, command, user=None):
        # As Docker does: /bin/sh -c, with the stage's ENV in the environment.
        exports = "".join(f"export {k}={shlex.quote(v)}; " for k, v in self.env.items())
        script = f"{exports}mkdir -p {shlex.quote(self.workdir)} && cd {shlex.quote(self.workdir)} && {command}"
        args = ["chroot"]
        who = user or self.user
        if who:
            args.append(f"--userspec={who}:{who}")
        args += [str(self.root), "/bin/sh", "-c", script]
        print(f"[{self.name}] RUN {command[:160]}", flush=True)
        subprocess.run(args, check=True, env={"PATH": "/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin",
                                               "HOME": "/root", "LANG": "C.UTF-8"})


def copy(src, dst):
    dst.parent.mkdir(parents=True, exist_ok=True)
    if src.is_dir():
        shutil.copytree(src, dst, symlinks=True, dirs_exist_ok=True)
    else:
        shutil.copy2(src, dst)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--base", required=True, type=Path, help="root file system for FROM")
    ap.add_argument("--work", required=True, type=Path, help="where the stages' chroots go")
    ap.add_argument("--build-arg", action="append", default=[], help="NAME=VALUE")
    a = ap.parse_args()
    if os.geteuid() != 0:
        sys.exit("dockerfile_chroot: chroot needs root")
    build_args = dict(x.split("=", 1) for x in a.build_arg)
    variables, stages, mounts = {}, {}, []
    stage = None
    try:
        for keyword, arg in instructions((ROOT / "Dockerfile").read_text()):
            scope = dict(variables, **(stage.env if stage else {}))
            if keyword == "ARG":
                name, _, default = arg.partition("=")
                variables[name] = build_args.get(name, default)
            elif keyword == "FROM":
                words = arg.split()
                name = words[2] if len(words) == 3 and words[1].upper() == "AS" else f"stage{len(stages)}"
                root = a.work / name
                if root.exists():
                    for what in ("proc", "dev"):
                        subprocess.run(["umount", "-R", str(root / what)], stderr=subprocess.DEVNULL)
                        if os.path.ismount(root / what):  # never delete through a bind mount of /dev
                            sys.exit(f"dockerfile_chroot: {root / what} is still mounted; unmount it first")
                    shutil.rmtree(root)
                print(f"[{name}] FROM {expand(words[0], variables)}: a copy of {a.base}", flush=True)
                root.parent.mkdir(parents=True, exist_ok=True)
                subprocess.run(["cp", "-a", str(a.base), str(root)], check=True)  # keeps /dev's device nodes
                shutil.copy2("/etc/resolv.conf", root / "etc/resolv.conf")
                for what, opts in (("proc", ["-t", "proc", "proc"]), ("dev", ["--rbind", "/dev"])):
                    subprocess.run(["mount", *opts, str(root / what)], check=True)
                    mounts.append(root / what)
                stage = stages[name] = Stage(root, name)
            elif keyword == "ENV":
                words = shlex.split(arg)
                if len(words) == 2 and "=" not in words[0]:
                    words = [f"{words[0]}={words[1]}"]
                for w in words:
                    k, _, v = w.partition("=")
                    stage.env[k] = expand(v, scope)
            elif keyword == "WORKDIR":
                stage.workdir = expand(arg, scope)
                stage.path(stage.workdir).mkdir(parents=True, exist_ok=True)
            elif keyword == "COPY":
                words = shlex.split(arg)
                source = None
                if words[0].startswith("--from="):
                    source = stages[words[0].split("=", 1)[1]]
                    words = words[1:]
                *srcs, dst = words
                target = dst if dst.startswith("/") else os.path.join(stage.workdir, dst)
                for s in srcs:
                    if source is None and s == ".":
                        for rel in context_files():
                            copy(ROOT / rel, stage.path(target) / rel)
                        continue
                    origin = source.path(s) if source else ROOT / s
                    # Docker's rules: a directory's contents go into dst; a file goes
                    # into dst/ when dst ends with a slash, else it becomes dst.
                    into_dir = origin.is_file() and dst.endswith("/")
                    copy(origin, stage.path(target) / origin.name if into_dir else stage.path(target))
            elif keyword == "RUN":
                stage.run(expand(arg, scope))
            elif keyword == "USER":
                stage.user = arg
            elif keyword == "ENTRYPOINT":
                stage.entrypoint = json.loads(arg)
            elif keyword == "CMD":
                stage.cmd = json.loads(arg)
            else:
                sys.exit(f"dockerfile_chroot: Dockerfile instruction {keyword} is not handled")

        # The image in use: the README's smoke command, as the image's user, into /data.
        image = stage
        entry = " ".join(shlex.quote(w) for w in image.entrypoint)
        image.run(f"{entry} --version")
        image.run(f"{entry} run /opt/msnav/experiments/smoke.yaml --out /data/smoke.h5 --threads 2 --quiet")
        image.run("python3 /opt/msnav/scripts/analyze.py /data/smoke.h5 --out /data/smoke_report")
        image.run("test -s /data/smoke_report/report.md && ls -l /data /data/smoke_report")
        print("dockerfile_chroot: every stage built and the image ran the smoke experiment", flush=True)
    finally:
        for m in reversed(mounts):
            subprocess.run(["umount", "-R", "-l", str(m)], stderr=subprocess.DEVNULL)


if __name__ == "__main__":
    main()
