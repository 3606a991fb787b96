"""Counts from a run's log (stderr of the solver with /usr/bin/time -v appended):
python summarize.py LOG...  -> per log: linear solves (every Newton step factorizes, the failed
ones included: lines with "(factorization" plus line-search failures), pseudo-time steps,
whether pseudo-transient continuation was entered, wall-clock time, exit status."""
import re
import sys

for path in sys.argv[1:]:
    text = open(path).read()
    solves = len(re.findall(r"\(factorization ", text)) + len(re.findall(r"no decrease below|left the admissible range", text))
    ptc = len(re.findall(r"ptc\[dtau=[^\]]*\] it 1", text))
    wall = re.search(r"Elapsed \(wall clock\) time \(h:mm:ss or m:ss\): (\S+)", text)
    status = re.search(r"Exit status: (\d+)", text)
    print(f"{path}: linear solves {solves}, pseudo-time steps {ptc}, "
          f"PTC entered {'yes' if 'pseudo-transient continuation' in text else 'no'}, "
          f"wall {wall.group(1) if wall else '?'}, exit {status.group(1) if status else '?'}")
