"""Issue 11, item 2: every user error of the command line is one line on
stderr naming its own option, exit status 2, before any computation (the
output folder is not even created). The README's user-error table is this
table; scene fields are in test_scene.py."""

import os

import pytest

from slosh.cli import main

RAO = ["rao", "lr1", "--omega-ratio", "0.9:1:0.1"]

# (arguments, the one line on stderr after "slosh: error: ")
ROWS = [
    (["run", "lr1", "--t-end", "0.001"], "--t-end: = 0.001 is out of range: allowed >= run.comm_step = 0.01 s (finite)"),
    (["run", "lr1", "--t-end", "-5"], "--t-end: = -5.0 is out of range: allowed >= run.comm_step = 0.01 s (finite)"),
    (["run", "lr1", "--t-end", "nan"], "--t-end: = nan is out of range: allowed >= run.comm_step = 0.01 s (finite)"),
    (["run", "lr1", "--t-end", "x"],
     "slosh run: argument --t-end: invalid float value: 'x' (see slosh run --help)"),
    (["run", "lr1", "--solvers", "modal,fem"],
     "--solvers: = 'fem' is out of range: allowed a comma-separated list of modal, sph (or none, with [ship])"),
    (["run", "lr1", "--solvers", "sph,sph"], "--solvers: = 'sph,sph' is out of range: allowed distinct names"),
    (["run", "lr1", "--coupling", "serial"],
     "slosh run: argument --coupling: invalid choice: 'serial' (choose from 'gauss-seidel', 'jacobi') "
     "(see slosh run --help)"),
    (["run", "lr1", "--kind", "c"],
     "slosh run: argument --kind: invalid choice: 'c' (choose from 'auto', 'python', 'native') (see slosh run --help)"),
    (["run", "lr1", "--resume"], "--resume: no checkpoint.npz in {out} to resume from (a completed run removes it)"),
    (["run", "nosuchscene"], None),  # the scene loader's own line (test_scene.py), checked for shape only
    (["run"], "slosh run: the following arguments are required: scene (see slosh run --help)"),
    (["osp", "lr1", "--t-end", "0"], "--t-end: = 0.0 is out of range: allowed >= run.comm_step = 0.01 s (finite)"),
    ([*RAO[:2], "--omega-ratio", "-1:1:0.1"],
     "--omega-ratio: = '-1:1:0.1' is out of range: allowed START:STOP:STEP with 0 < START <= STOP, STEP > 0, finite"),
    ([*RAO[:2], "--omega-ratio=-1:1:0.1"],
     "--omega-ratio: = '-1:1:0.1' is out of range: allowed START:STOP:STEP with 0 < START <= STOP, STEP > 0, finite"),
    ([*RAO[:2], "--omega-ratio", "1:0.5:0.1"],
     "--omega-ratio: = '1:0.5:0.1' is out of range: allowed START:STOP:STEP with 0 < START <= STOP, STEP > 0, finite"),
    ([*RAO[:2], "--omega-ratio", "abc"],
     "--omega-ratio: = 'abc' is not START:STOP:STEP with 0 < START <= STOP, STEP > 0, finite"),
    ([*RAO[:2], "--omega-ratio", "0.001:10:0.0001"],
     "--omega-ratio: = '0.001:10:0.0001' gives 99991 frequencies: allowed at most 10000"),
    ([*RAO[:2]], "slosh rao: the following arguments are required: --omega-ratio (see slosh rao --help)"),
    ([*RAO, "--periods", "-3"], "--periods: = -3 is out of range: allowed >= 2"),
    ([*RAO, "--periods", "0"], "--periods: = 0 is out of range: allowed >= 2"),
    ([*RAO, "--periods", "5", "--window", "6"], "--window: = 6 is out of range: allowed in [1, --periods = 5)"),
    ([*RAO, "--window", "0"], "--window: = 0 is out of range: allowed in [1, --periods = 300)"),
    ([*RAO, "--tol", "0"], "--tol: = 0.0 is out of range: allowed in (0, 1)"),
    ([*RAO, "--tol", "-0.1"], "--tol: = -0.1 is out of range: allowed in (0, 1)"),
    ([*RAO, "--workers", "0"], "--workers: = 0 is out of range: allowed >= 1"),
    ([*RAO, "--scheduler", "cloud"],
     "--scheduler: = 'cloud' is out of range: allowed 'local', 'serial' or a Dask scheduler address such as "
     "tcp://host:8786"),
    ([*RAO, "--solver", "fem"],
     "slosh rao: argument --solver: invalid choice: 'fem' (choose from 'modal', 'sph', 'none') (see slosh rao --help)"),
    ([*RAO, "--direction", "sideways"], None),
    ([*RAO, "--start", "modal"],
     "--start: = 'modal' is out of range: allowed with --solver sph, for a tank without [ship]"),
    ([*RAO, "--direction", "none", "--start", "previous"],
     "--start: = 'previous' is out of range: allowed with --direction up, down or both"),
    (["reproduce", "--scheduler", "x"],
     "--scheduler: = 'x' is out of range: allowed 'local', 'serial' or a Dask scheduler address such as "
     "tcp://host:8786"),
    (["reproduce", "--figures", "3,14"], "--figures: 14 is out of range: allowed 3-13"),
    (["reproduce", "--figures", "fig3"],
     "--figures: = 'fig3' is not a list of figure numbers: allowed 3-13, comma-separated"),
    (["nosuchcommand"], None),
]


@pytest.mark.parametrize("args,line", ROWS, ids=[" ".join(a) for a, _ in ROWS])
def test_user_error_is_one_line_naming_its_option(args, line, tmp_path, capsys):
    out = tmp_path / "o"
    code = main([*args, "--out", str(out)] if args[0] != "nosuchcommand" and args != ["run"] else args)
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and err.startswith("slosh: error: ") and "Traceback" not in err, err
    if line is not None:
        assert err.strip() == "slosh: error: " + line.format(out=out)
    assert not out.exists(), "nothing is computed or written before the check"


@pytest.mark.parametrize("make,line", [
    (lambda d: (d / "afile").write_text("x") and d / "afile" / "sub", "--out: {parent} is not a folder"),
    (lambda d: "/proc/slosh-out", "--out: cannot create the folder /proc/slosh-out: No such file or directory"),
    (lambda d: "/proc", "--out: cannot write in /proc: No such file or directory"),
])
def test_unusable_output_folder_is_one_line(make, line, tmp_path, capsys):
    path = make(tmp_path)
    assert main(["run", "lr1", "--t-end", "0.1", "--out", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.strip() == "slosh: error: " + line.format(parent=tmp_path / "afile"), err


@pytest.mark.integration
def test_full_disk_at_the_first_write_is_one_line(tmp_path, capsys):
    """signals.csv that is /dev/full (every write: ENOSPC): one line naming the
    file and the reason, exit 2; the FMUs built before it stay."""
    os.symlink("/dev/full", tmp_path / "signals.csv")
    assert main(["run", "lr1", "--t-end", "0.1", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1] == (f"slosh: error: writing {tmp_path / 'signals.csv'} failed at t = 0 s: No space left on device; "
                       "what reached the disk before is kept"), err
    assert (tmp_path / "fmus" / "TankMotion.fmu").exists()
