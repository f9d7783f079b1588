#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Runs the hostile-input corpus against the serpentine program and checks its promise:

    every bad input gives exactly one line on stderr, `serpentine: error: <file>: <field>: <what>`,
    exit code 2, and nothing written; never a signal, a hang, runaway memory, `internal:` or exit 0.

    run_hostile.py --exe build/src/cli/serpentine --corpus /tmp/hostile-corpus
                   [--samples samples] [--filter SUBSTR] [--timeout 30] [--skip-slow]
                   [--json-report FILE] [--list] [--remake] [--stdin devnull]

The corpus is made (make_corpus.py) when DIR has none or one made by another version of
make_corpus.py, or with --remake. Cases run one at a time,
each in a fresh temporary directory (its working directory, output directory and TMPDIR), with
stdin closed, under a time limit (SIGKILL after it) and, unless HOSTILE_NO_RLIMIT=1 (ASan builds),
an address-space limit of 6 GiB. One line per case, then a summary; exit code 1 if any case fails.
"""
import argparse
import hashlib
import json
import os
import re
import resource
import shutil
import signal
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, HERE)

PREFIX = "serpentine: error: "
AS_LIMIT = 6 << 30
FSIZE_LIMIT = 4 << 30
LONG_LINE = 2000  # an error line longer than this echoes the input back

OBJ_TOKENS = {"v", "vt", "vn", "vp", "f", "l", "p", "o", "g", "s", "usemtl", "mtllib", "#"}
MTL_TOKENS = {"newmtl", "Ka", "Kd", "Ks", "Ke", "Ns", "Ni", "d", "Tr", "Tf", "illum", "map_Ka", "map_Kd",
              "map_Ks", "map_Ke", "map_Ns", "map_d", "map_Bump", "map_bump", "bump", "norm", "map_Kn", "disp",
              "decal", "refl", "Pr", "Pm", "Ps", "Pc", "Pcr", "aniso", "anisor", "map_Pr", "map_Pm", "map_Ps",
              "#"}
NAMED = {"o", "g", "usemtl", "newmtl", "mtllib"}


def snapshot(root):
    """{relative path: (type, size, sha1 or link target)} of everything under root."""
    out = {}
    if not os.path.lexists(root):
        return out
    for dirpath, dirnames, filenames in os.walk(root):
        for n in dirnames + filenames:
            p = os.path.join(dirpath, n)
            rel = os.path.relpath(p, root)
            if os.path.islink(p):
                out[rel] = ("link", 0, os.readlink(p))
            elif os.path.isdir(p):
                out[rel] = ("dir", 0, "")
            elif os.path.isfile(p):
                h = hashlib.sha1()
                with open(p, "rb") as f:
                    for block in iter(lambda: f.read(1 << 20), b""):
                        h.update(block)
                out[rel] = ("file", os.path.getsize(p), h.hexdigest())
            else:
                out[rel] = ("other", 0, "")
    return out


def temporaries(roots):
    found = set()
    for root in roots:
        if not root or not os.path.isdir(root):
            continue
        for dirpath, dirnames, filenames in os.walk(root):
            for n in dirnames + filenames:
                if ".tmp-" in n:
                    found.add(os.path.join(dirpath, n))
    return found


def stray_outside():
    """Files a case must never make outside its directories (--name /tmp/...)."""
    d = "/tmp"
    try:
        return {os.path.join(d, n) for n in os.listdir(d) if n.startswith("serpentine_hostile_abs")}
    except OSError:
        return set()


def prepare(out, prep):
    for op in prep or []:
        p = os.path.join(out, op[1])
        if op[0] == "dir":
            os.makedirs(p, exist_ok=True)
        elif op[0] == "file":
            os.makedirs(os.path.dirname(p), exist_ok=True)
            with open(p, "w") as f:
                f.write(op[2])
        elif op[0] == "symlink":
            os.symlink(op[2], p)


def obj_problems(out):
    """Lines in the written OBJ/MTL files that are not well-formed records (an injected name)."""
    problems = []
    for dirpath, _, filenames in os.walk(out):
        for n in filenames:
            if not n.endswith((".obj", ".mtl")):
                continue
            p = os.path.join(dirpath, n)
            data = open(p, "rb").read()
            if b"\0" in data:
                problems.append("%s holds a NUL byte" % n)
            if b"\r" in data:
                problems.append("%s holds a carriage return" % n)
            tokens = OBJ_TOKENS if n.endswith(".obj") else MTL_TOKENS
            for i, raw in enumerate(data.split(b"\n"), 1):
                line = raw.decode("utf-8", "replace")
                if not line.strip():
                    continue
                tok = line.split()[0]
                if tok.startswith("#"):
                    continue
                if tok not in tokens:
                    problems.append("%s:%d: not a record: %r" % (n, i, line[:80]))
                    continue
                if tok in NAMED:
                    rest = line[len(tok):]
                    if not rest.startswith(" ") or not rest.strip():
                        problems.append("%s:%d: %s without a name: %r" % (n, i, tok, line[:80]))
                    elif any(ord(ch) < 32 for ch in rest):
                        problems.append("%s:%d: control character in %r" % (n, i, line[:80]))
                    if tok == "mtllib" and not os.path.isfile(os.path.join(dirpath, rest.strip())):
                        problems.append("%s:%d: mtllib names a file it did not write: %r" % (n, i, line[:80]))
                if tok == "v" and "123456789" in line:
                    problems.append("%s:%d: the injected vertex: %r" % (n, i, line[:80]))
    for dirpath, _, filenames in os.walk(out):
        for n in filenames:
            if n.endswith(".gltf"):
                try:
                    json.load(open(os.path.join(dirpath, n), encoding="utf-8"))
                except Exception as e:  # noqa: BLE001
                    problems.append("%s is not valid JSON: %s" % (n, e))
    return problems


TIME_SCALE = float(os.environ.get("HOSTILE_TIME_SCALE", "1"))

def run_one(exe, case, paths, timeout, stdin_mode, rlimit):
    work = tempfile.mkdtemp(prefix="hostile-")
    out, cwd, tmp = (os.path.join(work, d) for d in ("out", "cwd", "tmp"))
    for d in (out, cwd, tmp):
        os.makedirs(d)
    prepare(out, case["prep"])
    before_out = snapshot(out)
    subst = dict(paths, o=out)

    def fill(a):
        for k, v in subst.items():
            a = a.replace("{%s}" % k, v)
        return a

    argv = [exe] + [fill(a) for a in case["argv"]]
    # a corpus file a case names must be there (unless it is meant to be missing)
    corpus = paths["c"]
    absent = [a for a in argv[1:] if a.startswith(corpus + "/") and not os.path.lexists(a)
              and "/missing" not in a and "no_such" not in a]
    env = dict(os.environ, TMPDIR=tmp, LC_ALL="C")
    env.pop("TERM", None)

    def limits():
        if rlimit:
            resource.setrlimit(resource.RLIMIT_AS, (AS_LIMIT, AS_LIMIT))
        resource.setrlimit(resource.RLIMIT_CORE, (0, 0))
        resource.setrlimit(resource.RLIMIT_FSIZE, (FSIZE_LIMIT, FSIZE_LIMIT))
        if stdin_mode == "closed":
            os.close(0)

    err_path, out_path = os.path.join(work, "stderr"), os.path.join(work, "stdout")
    with open(err_path, "wb") as ferr, open(out_path, "wb") as fout:
        start = time.monotonic()
        try:
            proc = subprocess.Popen(argv, cwd=cwd, env=env, stdout=fout, stderr=ferr,
                                    stdin=subprocess.DEVNULL, preexec_fn=limits, start_new_session=True)
        except OSError as e:  # the program is being relinked, or gone
            shutil.rmtree(work, ignore_errors=True)
            raise SystemExit("run_hostile: cannot run %s: %s" % (exe, e))
        killed = False
        status, usage = None, None
        while True:
            pid, st, ru = os.wait4(proc.pid, os.WNOHANG)
            if pid:
                status, usage = st, ru
                break
            if time.monotonic() - start > timeout:
                try:
                    os.killpg(proc.pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
                _, status, usage = os.wait4(proc.pid, 0)
                killed = True
                break
            time.sleep(0.005)
        elapsed = time.monotonic() - start
        proc.returncode = os.waitstatus_to_exitcode(status)
    # the process group may have left children behind (it should not); end them by the group id
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass
    code = proc.returncode
    stderr = open(err_path, "rb").read().decode("utf-8", "replace")
    stdout_size = os.path.getsize(out_path)
    result = {"name": case["name"], "argv": argv, "code": code, "time": elapsed, "killed": killed,
              "maxrss_mb": usage.ru_maxrss / 1024.0 if usage else 0.0, "stderr": stderr,
              "stdout_bytes": stdout_size}
    after_out = snapshot(out)
    leftovers = {"cwd": sorted(snapshot(cwd)), "tmp": sorted(snapshot(tmp)),
                 "work": sorted(n for n in os.listdir(work) if n not in ("out", "cwd", "tmp", "stderr", "stdout"))}
    result["out_before"], result["out_after"] = before_out, after_out
    result["leftovers"] = leftovers
    result["obj_problems"] = obj_problems(out) if case["check"] == "obj_safe" and code == 0 else []
    result["absent"] = absent
    shutil.rmtree(work, ignore_errors=True)
    return result


def judge(case, r, max_rss_mb=4096):
    """The reasons a result breaks the promise; empty when it keeps it."""
    reasons = []
    if r["maxrss_mb"] > max_rss_mb:
        reasons.append(("runaway memory", "peak resident memory %.0f MB (limit %d MB)" % (r["maxrss_mb"], max_rss_mb)))
    allowed = case["code"] if isinstance(case["code"], tuple) else (case["code"],)
    code = r["code"]
    lines = [ln for ln in r["stderr"].splitlines() if ln.strip()]
    errors = [ln for ln in lines if ln.startswith(PREFIX)]
    if r["killed"]:
        reasons.append(("timeout", "killed after %.0f s (peak %.0f MB)" % (r["time"], r["maxrss_mb"])))
    elif code < 0:
        reasons.append(("crash", "died of signal %s" % signal.Signals(-code).name
                        if -code in signal.Signals._value2member_map_ else "signal %d" % -code))
    elif code not in allowed:
        if code == 0:
            reasons.append(("accepted", "exit 0 on bad input"))
        else:
            reasons.append(("exit code", "exit %d, expected %s" % (code, "/".join(map(str, allowed)))))
    if case["max_time"] and r["time"] > case["max_time"] * TIME_SCALE and not r["killed"]:
        reasons.append(("too slow", "took %.1f s, limit %.0f s" % (r["time"], case["max_time"])))
    failed = r["killed"] or code != 0
    if failed and not r["killed"] and code > 0:
        if not errors:
            reasons.append(("no error line", "no '%s' line on stderr" % PREFIX.strip()))
        else:
            if len(errors) > 1:
                reasons.append(("several error lines", "%d error lines" % len(errors)))
            if lines[-1] != errors[-1]:
                reasons.append(("error line not last", "stderr goes on after the error line"))
            last = errors[-1][len(PREFIX):]
            if last.startswith("internal:"):
                reasons.append(("internal", "an internal error on bad input"))
            elif code == 1:
                pass  # an I/O failure (allowed only where the case says so)
            if last.count(": ") < 2 and not last.startswith("internal:"):
                reasons.append(("note: line format", "not '<file>: <field>: <what>': %r" % last[:120]))
            if len(errors[-1]) > LONG_LINE:
                reasons.append(("runaway message", "the error line is %d characters" % len(errors[-1])))
            exp = case["expect"]
            if exp and code == 2:
                alts = exp if isinstance(exp, list) else [exp]
                if not any(a in last for a in alts):
                    reasons.append(("message", "does not name %s" % " or ".join(repr(a) for a in alts)))
        stray = [ln for ln in lines if not ln.startswith("serpentine: ")]
        if stray and not case.get("allow_stray"):
            reasons.append(("stray stderr", "%d line(s) not from serpentine, first: %r" % (len(stray), stray[0][:100])))
    # nothing written
    if failed:
        if case["prep"] is not None:
            if r["out_after"] != r["out_before"]:
                added = sorted(set(r["out_after"]) - set(r["out_before"]))
                changed = sorted(k for k in r["out_before"] if r["out_after"].get(k) != r["out_before"][k])
                reasons.append(("wrote output", "the output directory changed: added %s changed %s"
                                % (added[:6], changed[:6])))
        elif r["out_after"]:
            reasons.append(("wrote output", "wrote %s" % sorted(r["out_after"])[:6]))
    lo = r["leftovers"]
    if lo["cwd"]:
        reasons.append(("wrote output", "wrote into the working directory: %s" % lo["cwd"][:6]))
    if lo["tmp"] and not r["killed"]:
        reasons.append(("left temporary", "left in TMPDIR: %s" % lo["tmp"][:6]))
    if lo["work"]:
        reasons.append(("wrote output", "wrote beside the output directory: %s" % lo["work"][:6]))
    if r.get("new_tmp"):
        reasons.append(("left temporary", "left %s" % sorted(r["new_tmp"])[:4]))
    if r.get("new_stray"):
        reasons.append(("wrote output", "wrote outside: %s" % sorted(r["new_stray"])[:4]))
    if r.get("absent"):
        reasons.append(("corpus", "the case names files the corpus does not have: %s" % r["absent"][:3]))
    for p in r["obj_problems"][:3]:
        reasons.append(("injected line", p))
    return reasons


def error_line(stderr):
    lines = [ln for ln in stderr.splitlines() if ln.strip()]
    errs = [ln for ln in lines if ln.startswith(PREFIX)]
    if errs:
        return errs[-1]
    return lines[-1] if lines else ""


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--exe", required=True, help="the serpentine program")
    ap.add_argument("--corpus", required=True, help="the corpus directory (made when missing)")
    ap.add_argument("--samples", default=os.path.normpath(os.path.join(HERE, "..", "..", "samples")),
                    help="the repository's samples/ (default: ../../samples from this script)")
    ap.add_argument("--filter", action="append", default=[], help="run cases whose name contains this (repeatable)")
    ap.add_argument("--exclude", action="append", default=[], help="skip cases whose name contains this")
    ap.add_argument("--timeout", type=float, default=30, help="seconds per case before SIGKILL (default 30)")
    ap.add_argument("--skip-slow", action="store_true", help="skip the cases marked slow")
    ap.add_argument("--every", type=int, default=int(os.environ.get("HOSTILE_EVERY", "1")),
                    help="run one case in N (the 1st, N+1st, ...; default 1, or HOSTILE_EVERY): the sanitized "
                         "build's share of the corpus")
    ap.add_argument("--remake", action="store_true", help="remake the corpus even when it is there")
    ap.add_argument("--json-report", help="write every result to this JSON file")
    ap.add_argument("--list", action="store_true", help="list the cases and exit")
    ap.add_argument("--stdin", choices=["closed", "devnull"], default="closed",
                    help="the program's stdin: closed (default) or /dev/null")
    ap.add_argument("--max-rss-mb", type=int, default=4096,
                    help="peak resident memory a case may use, MB (default 4096; the address space is capped at 6 GiB)")
    ap.add_argument("--strict", action="store_true",
                    help="count the notes (an error line not of the form <file>: <field>: <what>) as failures")
    ap.add_argument("-v", "--verbose", action="store_true", help="print the whole stderr of failing cases")
    args = ap.parse_args()

    import cases as cases_mod
    all_cases = cases_mod.CASES
    selected = [c for c in all_cases
                if (not args.filter or any(f in c["name"] for f in args.filter))
                and not any(x in c["name"] for x in args.exclude)]
    selected = selected[::max(1, args.every)]
    if args.list:
        for c in selected:
            print("%-70s %s%s" % (c["name"], " ".join(c["argv"]), "  [slow]" if c["slow"] else ""))
        print("%d cases" % len(selected))
        return 0

    exe = os.path.abspath(args.exe)
    if not os.access(exe, os.X_OK):
        sys.stderr.write("run_hostile: %s is not an executable\n" % exe)
        return 2
    corpus = os.path.abspath(args.corpus)
    import make_corpus
    stamp = os.path.join(corpus, "CORPUS_STAMP")
    current = open(stamp).read() if os.path.isfile(stamp) else ""
    if args.remake or current != make_corpus.corpus_stamp():
        if make_corpus.main(["make_corpus.py", corpus]) != 0:
            return 2
    samples = os.path.abspath(args.samples)
    have_assimp = os.path.isdir(cases_mod.ASSIMP)
    paths = {"c": corpus, "s": samples, "a": cases_mod.ASSIMP}
    rlimit = os.environ.get("HOSTILE_NO_RLIMIT") != "1"

    results, skipped = [], []
    failures = 0
    t0 = time.monotonic()
    watch = [corpus, samples]
    for c in selected:
        if c["slow"] and args.skip_slow:
            skipped.append((c["name"], "slow"))
            continue
        if c["needs"] == "assimp" and not have_assimp:
            skipped.append((c["name"], "assimp-testmodels not installed"))
            continue
        # HOSTILE_TIME_SCALE stretches every limit (the sanitized build runs about three times slower).
        timeout = (c["timeout"] or args.timeout) * TIME_SCALE
        tmp_before = temporaries(watch)
        stray_before = stray_outside()
        r = run_one(exe, c, paths, timeout, args.stdin, rlimit)
        r["new_tmp"] = temporaries(watch) - tmp_before
        r["new_stray"] = stray_outside() - stray_before
        for p in r["new_stray"]:  # written by a case: remove so the next case starts clean
            try:
                os.remove(p)
            except OSError:
                pass
        found = judge(c, r, args.max_rss_mb)
        notes = [x for x in found if x[0].startswith("note:")]
        reasons = found if args.strict else [x for x in found if not x[0].startswith("note:")]
        r["reasons"], r["notes"] = reasons, notes
        r["pass"] = not reasons
        r["expected"] = c["code"]
        results.append(r)
        if reasons:
            failures += 1
        line = error_line(r["stderr"]).replace("\n", " ")
        if len(line) > 200:
            line = line[:200] + "...(%d chars)" % len(line)
        code = "KILL" if r["killed"] else ("%d" % r["code"])
        print("%s %-64s %6.2fs exit=%-4s %s" % ("PASS" if not reasons else "FAIL", c["name"], r["time"], code, line),
              flush=True)
        for kind, text in (found if reasons else notes):
            print("     - %s: %s" % (kind, text), flush=True)
        if reasons:
            if args.verbose:
                for ln in r["stderr"].splitlines()[:20]:
                    print("       | " + ln[:300])
    total = time.monotonic() - t0
    print()
    print("%d cases, %d passed, %d failed, %d skipped, %.0f s" %
          (len(results) + len(skipped), len(results) - failures, failures, len(skipped), total))
    if failures:
        by_kind = {}
        for r in results:
            for kind, _ in r["reasons"]:
                by_kind.setdefault(kind, []).append(r["name"])
        for kind, names in sorted(by_kind.items(), key=lambda kv: -len(kv[1])):
            print("  %-22s %d" % (kind, len(names)))
    n_notes = sum(1 for r in results if r["notes"])
    if n_notes and not args.strict:
        print("  (%d passing cases have notes: an error line not of the form <file>: <field>: <what>)" % n_notes)
    if skipped and not args.skip_slow:
        for n, why in skipped[:5]:
            print("  skipped %s (%s)" % (n, why))
    if args.json_report:
        with open(args.json_report, "w") as f:
            json.dump([{k: (list(v) if isinstance(v, set) else v) for k, v in r.items()
                        if k not in ("out_before", "out_after")} | {"out_after": sorted(r["out_after"])}
                       for r in results], f, indent=1, default=str)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
