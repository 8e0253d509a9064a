"""A text quiz to a Canvas package, the user's path: quizgen beside text2qti on the same file.

    python benchmarks/text_quiz.py [--questions 200] [--repeat 3]

quizgen: ``quizgen import text QUIZ -o quiz.yaml`` then ``quizgen export quiz.yaml --format
canvas-qti``, two commands as a user runs them; text2qti: ``text2qti QUIZ``. Each command is a
new process, timed by the CPU seconds the children used (user + system) and by the wall clock;
the best of ``--repeat`` runs is printed. text2qti comes with the test extra.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def write_quiz(path: Path, n: int) -> None:
    """``n`` questions in text2qti's format: choices, multiple answers, short and numerical."""
    lines = ["Quiz title: Benchmark", ""]
    for k in range(1, n + 1):
        kind = k % 5
        lines.append(f"{k}.  Question {k}: what is {k} + {k}?")
        if kind == 0:
            lines += [f"=   {2 * k}"]
        elif kind == 1:
            lines += [f"a)  {2 * k - 1}", f"*b) {2 * k}", f"c)  {2 * k + 1}", "... Add them."]
        elif kind == 2:
            lines += [f"[*] {2 * k}", f"[*] {k} * 2", f"[ ] {k}"]
        elif kind == 3:
            lines += [f"*   {2 * k}", f"*   two times {k}"]
        else:
            lines += [f"=   {2 * k} +- 0.5"]
        lines.append("")
    path.write_text("\n".join(lines), encoding="utf-8")


def timed(commands: list[list[str]], cwd: Path) -> tuple[float, float]:
    """(CPU seconds of the children, wall seconds) for running ``commands`` one after another."""
    before = os.times()
    t0 = time.perf_counter()
    for cmd in commands:
        subprocess.run(cmd, cwd=cwd, check=True, capture_output=True)
    wall = time.perf_counter() - t0
    after = os.times()
    cpu = (after.children_user - before.children_user
           + after.children_system - before.children_system)
    return cpu, wall


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--questions", type=int, default=200)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    text2qti = shutil.which("text2qti")
    quizgen = shutil.which("quizgen")
    if text2qti is None or quizgen is None:
        sys.exit("needs the quizgen and text2qti commands (pip install -e '.[test]')")
    with tempfile.TemporaryDirectory(prefix="quizgen-textquiz-") as tmp:
        root = Path(tmp)
        quiz = root / "quiz.txt"
        write_quiz(quiz, args.questions)
        env_dir = root / "data"
        os.environ["QUIZGEN_DATA_DIR"] = str(env_dir)
        ours = [[quizgen, "import", "text", str(quiz), "-o", str(root / "quiz.yaml")],
                [quizgen, "export", "canvas-qti", "--bank", str(root / "quiz.yaml"),
                 "-o", str(root / "quiz.zip")]]
        theirs = [[text2qti, str(quiz)]]
        runs = {"quizgen": [timed(ours, root) for _ in range(args.repeat)],
                "text2qti": [timed(theirs, root) for _ in range(args.repeat)]}
    best = {k: min(v) for k, v in runs.items()}
    for name, (cpu, wall) in best.items():
        print(f"{name:9s} {args.questions} questions: cpu {cpu:5.2f} s, wall {wall:5.2f} s")
    ratio = best["quizgen"][0] / best["text2qti"][0]
    print(f"quizgen / text2qti (CPU): {ratio:.2f}×")


if __name__ == "__main__":
    main()
