"""``ringbuckle animate`` and ``ringbuckle plot`` on tiny runs (N = 32, a few steps).

References are independent of the drawing code: the frame count from the
number of snapshots and the stride, the pixel size from figure size x dpi, the
colours from the colour map, the physical scales from the formulas of
section II.A (`eqn:Pdefn`), the frames of the streaming GIF from the arrays fed in.
"""

import math
import os

import numpy as np
import pytest
from PIL import Image

import ringbuckle
from ringbuckle import cli
from ringbuckle.plotting import animation
from ringbuckle.theory import units
from ringbuckle.io import load_run

PHYS = dict(youngs=42e3, density=1000.0, radius=0.024, section="square", thickness=1e-3, tension=0.0025)


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    """21 snapshots (t = 0, 0.01, ..., 0.2) of an N = 32 ring at P = 12; no contact."""
    path = tmp_path_factory.mktemp("run") / "run.npz"
    ringbuckle.simulate(pressure=12.0, nodes=32, dt=0.01, t_end=0.2, out=path)
    return path


@pytest.fixture(scope="module")
def phys_run(tmp_path_factory):
    path = tmp_path_factory.mktemp("phys") / "phys.npz"
    ringbuckle.simulate(nodes=32, dt=0.01, t_end=0.05, out=path, **PHYS)
    return path


def _main(argv, capsys):
    """Run the CLI in-process; return (status, stderr lines)."""
    try:
        rc = cli.main(argv)
    except SystemExit as exc:       # argparse errors
        rc = exc.code
    err = capsys.readouterr().err
    return rc, [line for line in err.splitlines() if line.strip()]


def _frames(path):
    with Image.open(path) as im:
        out = []
        for k in range(im.n_frames):
            im.seek(k)
            out.append(np.asarray(im.convert("RGB")))
        return out


@pytest.mark.parametrize("every", [2, 3])
def test_gif_frame_count_and_size(tiny_run, tmp_path, capsys, every):
    out = tmp_path / "ring.gif"
    rc, err = _main(["animate", str(tiny_run), "-o", str(out), "--every", str(every), "--dpi", "50"], capsys)
    assert rc == 0, err
    n_snap = np.load(tiny_run)["t"].size
    assert n_snap == 21                      # t_end / dt + 1, the saved snapshots
    # reference: snapshots 0, K, 2K, ... plus the last one if the stride misses it
    expected = math.ceil(n_snap / every) + (1 if (n_snap - 1) % every else 0)
    frames = _frames(out)
    assert len(frames) == expected
    with Image.open(out) as im:
        assert im.size == (4 * 50, 4 * 50)   # 4 x 4 inch figure at --dpi 50
        assert im.info.get("loop") == 0
    # colour by time: the ring is drawn in the map's first colour at t = 0 and its last at the end;
    # the map is viridis without its near-white end, so its last colour is viridis(0.78)
    import matplotlib

    from ringbuckle.plotting.style import dark_viridis

    cmap = dark_viridis()
    np.testing.assert_allclose(cmap(1.0), matplotlib.colormaps["viridis"](0.78), atol=2 / 255)

    # 12/255 per channel: the octree quantiser moves a flat colour by a few units at most
    def count(frame, c):
        rgb = np.array(cmap(c)[:3]) * 255
        return int(np.sum(np.all(np.abs(frame.astype(float) - rgb) < 12, axis=-1)))

    first, last = frames[0], frames[-1]
    assert count(first, 0.0) > 20 and count(first, 1.0) == 0
    assert count(last, 1.0) > 20 and count(last, 0.0) == 0
    assert not np.array_equal(first, last)


def test_max_frames_raises_the_stride(tiny_run, tmp_path, capsys):
    out = tmp_path / "ring.gif"
    rc, err = _main(["animate", str(tiny_run), "-o", str(out), "--max-frames", "6", "--dpi", "40"], capsys)
    assert rc == 0, err
    # 21 snapshots in at most 6 frames: stride 4 gives 0, 4, ..., 20 (6 frames, last included)
    assert len(_frames(out)) == 6
    assert "every 4" in err[-1]


@pytest.mark.parametrize("color", ["curvature", "tension"])
def test_colour_by_field(tiny_run, tmp_path, capsys, color):
    out = tmp_path / f"{color}.gif"
    rc, err = _main(["animate", str(tiny_run), "-o", str(out), "--color", color, "--every", "10",
                     "--dpi", "40"], capsys)
    assert rc == 0, err
    assert len(_frames(out)) == 3            # snapshots 0, 10, 20


def test_field_colour_scale_is_centred_on_the_circle(tiny_run):
    # the circle's curvature is 1 (radius a = 1): the diverging map's centre is the undeformed ring
    from ringbuckle.plotting.animation import field_norm

    norm = field_norm(animation.open_run_lazy(tiny_run), "kappa")
    # the first frame is the noisy circle (eps = 5e-3 of a): its mean curvature is 1 to O(eps^2)
    assert norm.vcenter == pytest.approx(1.0, abs=1e-3)
    assert norm.vmin < norm.vcenter < norm.vmax


def test_status_line_in_words():
    from ringbuckle.plotting.animation import _status_line

    assert _status_line({"status": "completed", "params": {"t_end": 0.2}}) == \
        "run completed: reached t_end = 0.2, no self-contact"
    assert _status_line({"status": "contact", "contact_time": 0.93}, t_ms=10.0) == \
        "stopped at self-contact, t = 0.93 (9.3 ms)"
    assert _status_line({"status": "failed", "message": "Newton diverged"}) == "run FAILED: Newton diverged"


def test_skip_static_drops_the_still_start(tmp_path, capsys):
    # a run whose first frames are the same circle: x, y equal in frames 0-9, moving after
    path = tmp_path / "still.npz"
    ringbuckle.simulate(pressure=12.0, nodes=32, dt=0.01, t_end=0.2, init="mode", mode=3, alpha0=0.05, out=path)
    data = dict(np.load(path))
    for key in ("x", "y"):
        data[key][:10] = data[key][0]
    run = ringbuckle.load_run(path)          # written through RunResult.save: a fresh digest
    run.x, run.y = data["x"], data["y"]
    run.meta.pop("arrays_sha256", None)
    run.save(path)
    from ringbuckle.plotting.animation import static_frames

    lazy = animation.open_run_lazy(path)
    idx = np.arange(lazy.t.size)
    # reference: frames 0..9 did not move (exactly equal), frame 10 did (by more than 1e-6 of a):
    # drop 0..8, keep frame 9, the last still one
    moved = np.max(np.hypot(data["x"][10] - data["x"][0], data["y"][10] - data["y"][0]))
    assert moved > 1e-6
    assert static_frames(lazy, idx, 1e-6) == 9
    out = tmp_path / "s.gif"
    rc, err = _main(["animate", str(path), "-o", str(out), "--skip-static", "--dpi", "40"], capsys)
    assert rc == 0, err
    # one pixel at 40 dpi is far more than frame 10's motion may be: at most 21 - 9 frames remain,
    # and the first frame is never the t = 0 one
    assert 2 <= len(_frames(out)) <= lazy.t.size - 9


def test_streaming_gif_round_trip(tmp_path, rng):
    # frames with few colours survive quantisation exactly: the decoded frames are the input
    palette = np.array([[255, 255, 255], [0, 0, 0], [220, 20, 60], [44, 95, 168]], np.uint8)
    frames = [palette[rng.integers(0, 4, size=(24, 40))] for _ in range(5)]
    with open(tmp_path / "a.gif", "wb") as fh:
        w = animation.StreamingGifWriter(fh, (40, 24), fps=10)
        for f in frames:
            w.add(f)
        w.close()
    got = _frames(tmp_path / "a.gif")
    assert len(got) == 5
    for a, b in zip(frames, got, strict=True):
        np.testing.assert_array_equal(a, b)
    with Image.open(tmp_path / "a.gif") as im:
        assert im.info["duration"] == 100    # 10 fps = 10 centiseconds


def test_lazy_run_reads_rows_and_equals_load_run(tiny_run):
    lazy = animation.open_run_lazy(tiny_run)
    full = load_run(tiny_run)
    for k in ("x", "y", "kappa", "lam"):
        rows = lazy.fields[k]
        assert isinstance(rows, animation.RowReader)          # not read into memory
        ref = getattr(full, k)
        np.testing.assert_array_equal(np.asarray(rows), ref)   # bit for bit
        np.testing.assert_array_equal(rows[7], ref[7])
        np.testing.assert_array_equal(rows[-1], ref[-1])
        np.testing.assert_array_equal(rows[3:9], ref[3:9])
    assert lazy.field_range("x") == (full.x.min(), full.x.max())
    # 21 snapshots <= 256: the colour limits are the percentiles of the whole field
    assert lazy.field_percentiles("lam") == tuple(np.percentile(full.lam, [1, 99]))


def test_frame_indices_reference():
    for n, k in [(21, 2), (21, 3), (1, 1), (2, 5), (100, 7)]:
        idx, _ = animation.frame_indices(n, k)
        ref = sorted(set(range(0, n, k)) | {n - 1})
        assert idx.tolist() == ref


def test_interrupt_leaves_no_file(tiny_run, tmp_path, capsys, monkeypatch):
    out = tmp_path / "ring.gif"
    out.write_bytes(b"old")
    calls = []

    def add(self, rgb):
        calls.append(1)
        if len(calls) == 3:
            raise KeyboardInterrupt

    monkeypatch.setattr(animation.StreamingGifWriter, "add", add)
    rc, err = _main(["animate", str(tiny_run), "-o", str(out), "--dpi", "40"], capsys)
    assert rc == 130 and len(err) == 1
    assert out.read_bytes() == b"old"                     # untouched
    assert sorted(os.listdir(tmp_path)) == ["ring.gif"]   # no temporary left


def _bad_cases(tmp_path, tiny_run):
    notrun = tmp_path / "notrun.npz"
    np.savez(notrun, a=np.zeros(3))
    text = tmp_path / "text.npz"
    text.write_text("hello")
    r = str(tiny_run)
    return {
        "no such file": ["animate", str(tmp_path / "nope.npz"), "-o", str(tmp_path / "o.gif")],
        "not a run (npz)": ["animate", str(notrun), "-o", str(tmp_path / "o.gif")],
        "not a run (text)": ["animate", str(text), "-o", str(tmp_path / "o.gif")],
        "colour": ["animate", r, "-o", str(tmp_path / "o.gif"), "--color", "rainbow"],
        "unit": ["animate", r, "-o", str(tmp_path / "o.gif"), "--units", "furlongs"],
        "suffix": ["animate", r, "-o", str(tmp_path / "o.png")],
        "directory": ["animate", r, "-o", str(tmp_path / "missing" / "o.gif")],
        "physical w/o units": ["animate", r, "-o", str(tmp_path / "o.gif"), "--units", "physical"],
        "every": ["animate", r, "-o", str(tmp_path / "o.gif"), "--every", "0"],
        "fps": ["animate", r, "-o", str(tmp_path / "o.gif"), "--fps", "0"],
        "plot no such file": ["plot", str(tmp_path / "nope.npz"), "-o", str(tmp_path / "o.png")],
        "plot not a run": ["plot", str(notrun), "-o", str(tmp_path / "o.png")],
        "plot suffix": ["plot", r, "-o", str(tmp_path / "o.jpg")],
        "plot directory": ["plot", r, "-o", str(tmp_path / "missing" / "o.pdf")],
        "plot unit": ["plot", r, "-o", str(tmp_path / "o.png"), "--units", "physical"],
    }


def test_bad_inputs(tiny_run, tmp_path, capsys, monkeypatch):
    cases = _bad_cases(tmp_path, tiny_run)
    before = set(os.listdir(tmp_path))
    for name, argv in cases.items():
        rc, err = _main(argv, capsys)
        assert rc == 2, name
        assert len(err) == 1 and "Traceback" not in err[0], (name, err)
        assert set(os.listdir(tmp_path)) == before, name           # no output, no temporary
    # MP4 without ffmpeg on PATH: a clear message, not a crash in matplotlib
    monkeypatch.setenv("PATH", str(tmp_path))
    rc, err = _main(["animate", str(tiny_run), "-o", str(tmp_path / "o.mp4")], capsys)
    assert rc == 2 and len(err) == 1 and "ffmpeg" in err[0]
    assert set(os.listdir(tmp_path)) == before


def test_physical_run_scales_and_labels(phys_run, tmp_path, capsys):
    run = load_run(phys_run)
    phys = run.meta["physical"]
    # P and t* by hand (square section: A = h^2, I = h^4/12; eqn:Pdefn), and by ring_parameters
    h, a, E, rho, gamma = PHYS["thickness"], PHYS["radius"], PHYS["youngs"], PHYS["density"], PHYS["tension"]
    B = E * h**4 / 12
    assert run.params["pressure"] == units.ring_parameters(E, rho, a, "square", h, tension=gamma)["P"]
    assert run.params["pressure"] == pytest.approx(gamma * a**3 / B, rel=1e-13)   # rounding only
    t_star = a**2 * math.sqrt(rho * h**2 / B)
    assert phys["t_star"] == pytest.approx(t_star, rel=1e-13)
    assert phys["inputs"] == PHYS and phys["radius"] == a

    lazy = animation.open_run_lazy(phys_run)
    L, unit, t_ms = animation.scales(lazy, "physical")
    assert unit == "mm" and L == pytest.approx(24.0, rel=1e-15) and t_ms == pytest.approx(1e3 * t_star, rel=1e-13)
    assert animation.time_label(0.05, t_ms).endswith(f"({0.05 * 1e3 * t_star:.4g} ms)")

    from ringbuckle.plotting.quicklook import quicklook_figure

    fig, _ = quicklook_figure(phys_run, "physical")
    labels = [ax.get_xlabel() for ax in fig.axes]
    assert labels.count("t (ms)") == 3 and "x (mm)" in labels

    out = tmp_path / "p.gif"
    rc, err = _main(["animate", str(phys_run), "-o", str(out), "--units", "physical", "--dpi", "40"], capsys)
    assert rc == 0, err
    assert len(_frames(out)) == run.t.size


@pytest.mark.parametrize("suffix", [".png", ".pdf"])
def test_plot_writes(tiny_run, tmp_path, capsys, suffix):
    out = tmp_path / f"q{suffix}"
    rc, err = _main(["plot", str(tiny_run), "-o", str(out)], capsys)
    assert rc == 0 and len(err) == 1, err
    magic = {".png": b"\x89PNG", ".pdf": b"%PDF"}[suffix]
    assert out.read_bytes()[:4] == magic


def test_plot_selected_mode_and_energy(tmp_path):
    # a pure mode-3 seed (eqn:WNA_IC) at P = 12: the highlighted mode is the seeded one
    path = tmp_path / "m3.npz"
    res = ringbuckle.simulate(pressure=12.0, nodes=32, dt=0.01, t_end=0.1, init="mode", mode=3, out=path)
    # add energy arrays as the energy engineer will: they must appear in panel (d)
    # (written through RunResult.save, so the file carries the digest of its new arrays)
    run = ringbuckle.load_run(path)
    kinetic = np.linspace(0, 1, res.t.size)
    run.kinetic, run.bending, run.energy = kinetic, 1 + kinetic, 2 + kinetic
    run.save(path)
    from ringbuckle.plotting.quicklook import quicklook_figure

    fig, info = quicklook_figure(path)
    assert info["selected_mode"] == 3
    ax_d = fig.axes[3]
    assert ax_d.get_title() == "(d) energy drift, relative to the kinetic energy"
    ydata = {ln.get_label(): ln.get_ydata() for ln in ax_d.get_lines()}
    # E - E(0) on the scale max K (= 1 here): (2 + K) - 2 = K up to the rounding of 2 + K,
    # half an ulp of 2 (2.2e-16) in the sum, so at most one ulp of 2 after the subtraction
    np.testing.assert_allclose(ydata["(E − E(0)) / max K"], kinetic, rtol=0, atol=np.spacing(2.0))
    np.testing.assert_array_equal(ydata["K / max K"], kinetic)


def test_plot_header_states_the_step_control(tmp_path):
    # an adaptive run: the header gives rtol and the steps actually taken, not the first dt
    from ringbuckle.io import load_run
    from ringbuckle.plotting.quicklook import quicklook_figure

    path = tmp_path / "a.npz"
    ringbuckle.simulate(pressure=12.0, nodes=32, dt=0.01, t_end=0.1, init="mode", mode=3, rtol=1e-2, out=path)
    steps = load_run(path).meta["steps"]
    fig, _ = quicklook_figure(path)
    title = fig._suptitle.get_text()
    assert "adaptive steps, rtol = 0.01" in title and "dt = " not in title
    assert f"h = {steps['h_min']:.2g} … {steps['h_max']:.2g}" in title
    fixed = tmp_path / "f.npz"
    ringbuckle.simulate(pressure=12.0, nodes=32, dt=0.01, t_end=0.05, init="mode", mode=3, out=fixed)
    assert "fixed steps dt = 0.01" in quicklook_figure(fixed)[0]._suptitle.get_text()


@pytest.mark.slow
def test_contact_marked_on_last_frame(tmp_path, capsys):
    # P = 12 from 5 % noise touches itself at t ~ 0.9 (about 6 s with compilation)
    path = tmp_path / "c.npz"
    res = ringbuckle.simulate(pressure=12.0, nodes=32, dt=0.01, t_end=2.0, eps=0.05, out=path)
    assert res.status == "contact"
    out = tmp_path / "c.gif"
    rc, err = _main(["animate", str(path), "-o", str(out), "--every", "20", "--dpi", "50"], capsys)
    assert rc == 0, err
    frames = _frames(out)
    crimson = np.array([220, 20, 60])     # the contact marker and status text colour

    def n_crimson(f):
        return int(np.sum(np.all(np.abs(f.astype(float) - crimson) < 30, axis=-1)))

    assert n_crimson(frames[0]) == 0 and n_crimson(frames[-1]) > 10


def test_mp4_through_a_stand_in_ffmpeg(tiny_run, tmp_path, capsys, monkeypatch):
    # No ffmpeg on the test machine: a stand-in that counts the raw RGBA bytes matplotlib pipes
    # to it and writes them to its last argument. Frames = bytes / (width * height * 4).
    bindir = tmp_path / "bin"
    bindir.mkdir()
    fake = bindir / "ffmpeg"
    fake.write_text('#!/bin/sh\nfor last; do :; done\nwc -c > "$last"\n')
    fake.chmod(0o755)
    monkeypatch.setenv("PATH", f"{bindir}:{os.environ['PATH']}")
    out = tmp_path / "ring.mp4"
    rc, err = _main(["animate", str(tiny_run), "-o", str(out), "--every", "5", "--dpi", "40"], capsys)
    assert rc == 0, err
    n_bytes = int(out.read_text().split()[0])
    assert n_bytes == 5 * 160 * 160 * 4      # snapshots 0, 5, 10, 15, 20 of 160 x 160 px RGBA
    assert sorted(os.listdir(tmp_path)) == ["bin", "ring.mp4"]     # the temporary was renamed
