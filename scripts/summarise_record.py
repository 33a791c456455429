#!/usr/bin/env python3
"""Prints tempo-record's JSON summary as a table: per condition, demonstrations, judged ok, measured
completion time against the command, QA counters.

usage: summarise_record.py RECORD_SUMMARY.json"""
import json
import sys


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    try:
        with open(sys.argv[1]) as f:
            s = json.load(f)
    except (OSError, ValueError) as e:
        sys.exit(f"summarise_record.py: {sys.argv[1]}: {e}")
    print(f"{'task':<5}{'T [s]':>7}{'demos':>7}{'judged ok':>11}{'measured [s]':>14}{'worst err':>11}{'sat':>6}{'lost':>6}")
    for c in s["conditions"]:
        # Conditions where no demonstration wrote have no time (null); untimed ones are not averaged.
        timed = c["measured_time_mean_s"] is not None
        measured = f"{c['measured_time_mean_s']:>14.2f}" if timed else f"{'-':>14}"
        worst = f"{100 * c['worst_relative_error']:>10.1f}%" if timed else f"{'-':>11}"
        untimed = c.get("untimed_demos", 0)
        print(f"{c['task']:<5}{c['commanded_time_s']:>7.2f}{c['demos']:>7}{c['judged_ok']:>11}{measured}{worst}"
              f"{c['saturation_ticks']:>6}{c['contact_lost_ticks']:>6}"
              + (f"  ({untimed} without a completion time)" if untimed else "")
              + "".join(f"  {n} {reason}" for reason, n in sorted(c.get("judged_failed", {}).items())))


if __name__ == "__main__":
    main()
