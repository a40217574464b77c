#!/usr/bin/python3
"""Runs the commands the documentation shows, as written.

Reads README.md and docs/*.md and, in a fresh work directory that has `build`, `data` and
`scripts` linked to the build and source trees (so commands run as they would from the
root of a built checkout, and their output files land in the work directory):

  ```sh            every line runs, the block as one bash script (set -euo pipefail);
                   a line ending in `# exit N` must exit with N instead of 0
  ```sh check      each line's program must exist and answer `--help` with exit 0
                   (benchmarks and the set-up scripts: too long for the test suite)
  ```text          when its first line starts with `$ `: a transcript. Each `$ ` command
                   runs (stdout and stderr together) and must print the lines that follow
                   it; a line `...` stands for any number of lines, `...` inside a line for
                   any text; a last line `[exit N]` expects exit code N

Every subcommand that `build/cafes --help` lists must run in at least one block, and
every option of every subcommand must be named in docs/ (docs/cli.md, or the page it links
for that command). The standard output of every
block is kept in the work directory (`*.stdout`) next to the files the commands write, for
the schema test (tests/test_schemas.py).

The documentation also has to hold together: every relative link of README.md and
docs/*.md resolves, docs/README.md links every page of docs/, and no file of the
repository refers to the world outside it (a specification file or machine paths that a
clone does not have).
"""
import argparse
import os
import re
import shutil
import subprocess
import sys
import time

FENCE = re.compile(r"^```(\S*)[ \t]*(.*?)[ \t]*$")
EXIT_COMMENT = re.compile(r"^(?P<cmd>.*?)\s+#\s*exit\s+(?P<code>\d+)\b.*$")


def blocks(path):
    """(line number, info, extra, lines) of every fenced block of a Markdown file."""
    out, cur = [], None
    with open(path, encoding="utf-8") as f:
        for n, line in enumerate(f, 1):
            line = line.rstrip("\n")
            m = FENCE.match(line.strip())
            if cur is None and m and line.startswith("```"):
                cur = (n, m.group(1), m.group(2), [])
            elif cur is not None and line.strip() == "```":
                out.append(cur)
                cur = None
            elif cur is not None:
                cur[3].append(line)
    if cur is not None:
        raise SystemExit(f"{path}:{cur[0]}: unterminated code block")
    return out


def logical_lines(lines):
    """Joins backslash continuations."""
    out, acc = [], ""
    for line in lines:
        if line.endswith("\\"):
            acc += line[:-1] + " "
        else:
            out.append(acc + line)
            acc = ""
    if acc:
        out.append(acc)
    return out


def script_of(lines):
    body = ["set -euo pipefail"]
    for line in lines:
        m = EXIT_COMMENT.match(line)
        if m and not line.lstrip().startswith("#"):
            code = m.group("code")
            body.append("set +e; " + m.group("cmd") + "; rc=$?; set -e; "
                        f'[ "$rc" -eq {code} ] || {{ echo "expected exit {code}, got $rc: {m.group("cmd")}" >&2; exit 1; }}')
        else:
            body.append(line)
    return "\n".join(body) + "\n"


def line_matches(want, have):
    if "..." not in want:
        return want == have
    return re.fullmatch(".*".join(re.escape(p) for p in want.split("...")), have) is not None


def transcript_matches(want, have):
    """`...` alone on a line matches any number of lines (backtracking)."""
    def go(i, j):
        if i == len(want):
            return j == len(have)
        if want[i] == "...":
            return any(go(i + 1, k) for k in range(j, len(have) + 1))
        return j < len(have) and line_matches(want[i], have[j]) and go(i + 1, j + 1)
    return go(0, 0)


def transcripts(lines):
    """(command, expected lines, expected exit code) of a `$ ` transcript."""
    out = []
    for line in logical_lines(lines):
        if line.startswith("$ "):
            out.append([line[2:], [], 0])
        elif out:
            out[-1][1].append(line.rstrip())
    for t in out:
        while t[1] and t[1][-1] == "":
            t[1].pop()
        if t[1] and re.fullmatch(r"\[exit \d+\]", t[1][-1]):
            t[2] = int(t[1].pop()[6:-1])
    return out


LINK = re.compile(r"\]\(([^)\s]+)\)")
# What a clone of the repository does not contain; spelled in pieces so this file does not match.
OUTSIDE = [re.compile(p) for p in (r"DESIGN" + r"\.md", r"/work" + r"/(shared|team|main|wt-)", r"/tmp" + r"/bash_jobs")]
TEXT_SUFFIXES = (".md", ".txt", ".json", ".py", ".sh", ".cpp", ".hpp", ".h", ".cmake", ".csv", ".in", "")


def link_problems(src, docs):
    out = []
    for doc in docs:
        rel = os.path.relpath(doc, src)
        with open(doc, encoding="utf-8") as f:
            text = f.read()
        for target in LINK.findall(text):
            if re.match(r"^[a-z]+:", target) or target.startswith("#"):
                continue
            path = os.path.normpath(os.path.join(os.path.dirname(doc), target.split("#")[0]))
            if not os.path.exists(path):
                out.append(f"{rel}: the link {target} leads nowhere")
    index = os.path.join(src, "docs", "README.md")
    if os.path.exists(index):
        with open(index, encoding="utf-8") as f:
            linked = {os.path.normpath(t.split("#")[0]) for t in LINK.findall(f.read())}
        for doc in docs:
            if os.path.dirname(doc) == os.path.dirname(index) and doc != index and os.path.basename(doc) not in linked:
                out.append(f"docs/README.md does not link docs/{os.path.basename(doc)}")
    return out


def outside_references(src):
    files = subprocess.run(["git", "-C", src, "ls-files", "--cached", "--others", "--exclude-standard"],
                           capture_output=True, text=True).stdout.split()
    out = []
    for rel in files:
        p = os.path.join(src, rel)
        if not os.path.isfile(p) or not rel.endswith(TEXT_SUFFIXES) or rel.startswith("data/benchmarks/"):
            continue
        try:
            with open(p, encoding="utf-8") as f:
                for n, line in enumerate(f, 1):
                    if any(r.search(line) for r in OUTSIDE):
                        out.append(f"{rel}:{n}: refers to something outside the repository: {line.strip()[:120]}")
        except UnicodeDecodeError:
            continue
    return out


def option_problems(cafes, commands, docs):
    text = ""
    for doc in docs:
        if os.path.basename(os.path.dirname(doc)) == "docs":
            with open(doc, encoding="utf-8") as f:
                text += f.read()
    out = []
    for c in commands:
        if not re.search(r"^## `cafes " + re.escape(c) + r"\b", text, re.M):
            out.append(f"docs/cli.md has no section `## \`cafes {c} ...\``")
        h = subprocess.run([cafes, c, "--help"], capture_output=True, text=True).stdout
        for opt in sorted(set(re.findall(r"(?<![\w-])(--[a-zA-Z][\w-]*)", h)) - {"--help"}):
            if not re.search(re.escape(opt) + r"(?![\w-])", text):
                out.append(f"docs/ does not document `cafes {c} {opt}`")
    return out


def program_of(line):
    words = line.split()
    return words[0] if words else None


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--source", required=True)
    ap.add_argument("--build", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--timeout", type=float, default=300)
    ap.add_argument("--no-bench", action="store_true",
                    help="the build has no benchmarks (CAFES_BUILD_BENCH=OFF): skip checking build/bench_*")
    a = ap.parse_args()
    src, work = os.path.abspath(a.source), os.path.abspath(a.work)
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    for name, target in (("build", os.path.abspath(a.build)), ("data", os.path.join(src, "data")),
                         ("scripts", os.path.join(src, "scripts"))):
        os.symlink(target, os.path.join(work, name))

    docs = [os.path.join(src, "README.md")]
    docs_dir = os.path.join(src, "docs")
    if os.path.isdir(docs_dir):
        docs += sorted(os.path.join(docs_dir, f) for f in os.listdir(docs_dir) if f.endswith(".md"))

    failures, ran_text, counts = [], [], {"run": 0, "check": 0, "transcript": 0}

    def run(cmd, merge):
        t0 = time.monotonic()
        p = subprocess.run(["bash", "-c", cmd], cwd=work, stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT if merge else subprocess.PIPE, text=True, timeout=a.timeout)
        return p, time.monotonic() - t0

    for doc in docs:
        rel = os.path.relpath(doc, src)
        for n, info, extra, lines in blocks(doc):
            where = f"{rel}:{n}"
            if info == "sh" and extra == "check":
                for line in logical_lines(lines):
                    prog = program_of(line)
                    if prog is None or prog.startswith("#"):
                        continue
                    if a.no_bench and prog.startswith("build/bench_"):
                        continue
                    counts["check"] += 1
                    path = os.path.join(work, prog) if "/" in prog else shutil.which(prog)
                    if not path or not os.path.exists(path):
                        failures.append(f"{where}: `{prog}` does not exist")
                        continue
                    p, _ = run(f"{prog} --help", False)
                    if p.returncode != 0:
                        failures.append(f"{where}: `{prog} --help` exits {p.returncode}: {p.stderr.strip()[:400]}")
            elif info == "sh":
                if extra:
                    failures.append(f"{where}: unknown block marker `sh {extra}` (use `sh` or `sh check`)")
                    continue
                counts["run"] += 1
                ran_text.append("\n".join(lines))
                p, dt = run(script_of(lines), False)
                base = re.sub(r"[^A-Za-z0-9]+", "-", rel) + f"-{n}"
                with open(os.path.join(work, base + ".stdout"), "w") as f:
                    f.write(p.stdout)
                print(f"{where}: sh block, exit {p.returncode}, {dt:.2f} s")
                if p.returncode != 0:
                    failures.append(f"{where}: the block exits {p.returncode}:\n" + "\n".join(lines) +
                                    "\n--- stderr:\n" + p.stderr[-3000:])
            elif info == "text" and lines and lines[0].startswith("$ "):
                for cmd, want, code in transcripts(lines):
                    counts["transcript"] += 1
                    ran_text.append(cmd)
                    p, dt = run("set -o pipefail\n" + cmd, True)
                    have = [l.rstrip() for l in p.stdout.rstrip("\n").split("\n")] if p.stdout else []
                    print(f"{where}: $ {cmd}  (exit {p.returncode}, {dt:.2f} s)")
                    if p.returncode != code:
                        failures.append(f"{where}: `{cmd}` exits {p.returncode}, the transcript says {code}:\n" +
                                        p.stdout[-3000:])
                    elif not transcript_matches(want, have):
                        failures.append(f"{where}: `{cmd}` prints something else than the transcript shows.\n"
                                        "--- shown:\n" + "\n".join(want) + "\n--- printed:\n" + "\n".join(have))

    # every subcommand is shown running
    help_text = subprocess.run([os.path.join(work, "build", "cafes"), "--help"], capture_output=True, text=True).stdout
    sub = re.search(r"^SUBCOMMANDS:\s*$(.*)", help_text, re.M | re.S | re.I)
    commands = re.findall(r"^\s{2}(\S+)", sub.group(1), re.M) if sub else []
    if not commands:
        failures.append("could not read the subcommands from `build/cafes --help`")
    shown = "\n".join(ran_text)
    for c in commands:
        if not re.search(r"build/cafes\s+" + re.escape(c) + r"\b", shown):
            failures.append(f"the subcommand `cafes {c}` runs in no block of README.md or docs/*.md")

    failures += option_problems(os.path.join(work, "build", "cafes"), commands, docs)
    failures += link_problems(src, docs)
    failures += outside_references(src)

    print(f"{counts['run']} sh blocks, {counts['transcript']} transcript commands, {counts['check']} checked programs, "
          f"subcommands {', '.join(commands)}")
    if failures:
        print("\n\n".join(["FAILED:"] + failures), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
