"""The ``wriggle`` command line.

    wriggle flight [--out DIR]      the headline: left and right wriggle turns in closed-loop flight (Fig. 9)
    wriggle kinematic [--out DIR]   the kinematic wriggle study of the paper's Fig. 3
    wriggle wingbeat [--out DIR]    one wingbeat, flat and oval, through the wing models (Figs. 5-6)
    wriggle heading                 heading regulation by wriggle: steps or a mission
    wriggle reproduce               every experiment of the paper, figures and report.md
    wriggle calibrate               hinge stiffness, Phi_0 and the eq. (6) fit (to results/calibration)
    wriggle fmus                    the FMUs this installation ships, with their paths
    wriggle run SYSTEM [options]    run a system (one of the catalogue's, which wriggle run --help lists,
                                    an .ssd/.ssp, or one FMU) through the master
    wriggle info|validate|export|crosscheck SYSTEM, wriggle sweep|study, wriggle plot|animate CSV
    wriggle linearize SYSTEM        the plant's linear model about hover: A, B, C, D and its modes
    wriggle response SYSTEM         the closed loop's frequency response by sine dwell, a Bode plot
                                    (see wriggle CMD --help)

Errors are one line on stderr and a non-zero exit; ``--debug`` shows the traceback. The
commands live by family: systems.py (run, info, validate, export, crosscheck, fmus),
results.py (plot, animate), sweeps.py (sweep, study), paper.py (the paper's experiments),
linear.py (linearize, response);
common.py holds what they share.
"""
from __future__ import annotations

import sys

from . import linear, paper, results, sweeps, systems
from .common import Parser, Terminated, apply_limits, exit_code, note_replacing


def build_parser():
    """The argument parser of the wriggle command, every subcommand with its arguments."""
    from .. import __version__

    parser = Parser(prog="wriggle", description=__doc__.split("\n")[0])
    parser.add_argument("--debug", action="store_true", help="show tracebacks on errors")
    parser.add_argument("--version", action="version", version=f"wriggle {__version__} (FMI 2.0 and 3.0 co-simulation)",
                        help="print the version and exit")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    for family in (paper, systems, linear, results, sweeps):
        family.add(sub)
    return parser


def error_line(exc):
    """The one line an error shows: its message's first line with text (a message that starts
    with a line break would show nothing), or the error's kind if it has no message. An error
    of a kind that is a bug's (UNFORESEEN: a KeyError's bare "'controller'") says its kind and
    that it was not foreseen."""
    sentence = isinstance(exc, KeyError) and exc.args and isinstance(exc.args[0], str) and " " in exc.args[0]
    text = exc.args[0] if sentence else str(exc)  # (a KeyError's str() is its message quoted)
    lines = [line.strip() for line in text.splitlines() if line.strip()]
    if sentence or not isinstance(exc, UNFORESEEN):
        return lines[0] if lines else type(exc).__name__
    said = f"{type(exc).__name__}: {lines[0]}" if lines else type(exc).__name__
    return f"{said} (an error this tool did not foresee: wriggle --debug ... shows where; please report it)"


# the kinds of error a bug raises, whose words alone say nothing (a KeyError whose message is a
# sentence is this tool's own: error_line shows it as it is)
UNFORESEEN = (LookupError, TypeError, AttributeError, NameError, ArithmeticError, AssertionError)


def terminated(signum, frame, resend_after=0.01):
    """SIGTERM outside a run: a normal exit (Terminated), so that temporary folders are removed.
    Raised inside a finalizer (a __del__, such as a zip file's closing) Python would only print
    the exception and go on, so there the signal is sent again a moment later instead."""
    f = frame
    while f is not None:
        if f.f_code.co_name == "__del__":
            import os
            import threading

            threading.Timer(resend_after, os.kill, (os.getpid(), signum)).start()
            return
        f = f.f_back
    raise Terminated("interrupted by SIGTERM")


def main(argv=None):
    """The wriggle command: parses argv (default sys.argv[1:]) and returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    import signal

    saved = {sig: signal.getsignal(sig) for sig in (signal.SIGINT, signal.SIGTERM)}
    signal.signal(signal.SIGTERM, terminated)
    from wriggle.orchestrator import files

    files.ANNOUNCE.append(note_replacing)
    try:
        apply_limits(args)
        return args.func(args)
    except KeyboardInterrupt as exc:
        reason = getattr(exc, "reason", None) or (str(exc) if isinstance(exc, Terminated) else "interrupted")
        partial = getattr(exc, "partial", None)
        print(f"wriggle: {reason}" + (f"; the finished runs' rows are in {partial}" if partial else ""),
              file=sys.stderr)
        return exit_code(reason)
    except BrokenPipeError:  # wriggle ... | head: the reader has gone; nothing to say
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except SystemExit:
        raise
    except Exception as exc:  # one line for the user, the traceback only with --debug
        if args.debug:
            raise
        print(f"wriggle: error: {error_line(exc)}", file=sys.stderr)
        return 1
    finally:  # main() called from Python (tests, notebooks) leaves the caller's handlers as they were
        from wriggle.orchestrator.files import replaced_note

        note = replaced_note()
        if note:
            print(note, file=sys.stderr)
        files.ANNOUNCE.remove(note_replacing)
        for sig, handler in saved.items():
            signal.signal(sig, handler)


if __name__ == "__main__":
    sys.exit(main())
