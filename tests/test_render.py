"""Tests of soccer2d.render (pictures, GIFs, episodes) and the ``python -m soccer2d`` CLI."""

from __future__ import annotations

import re
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from PIL import Image

import soccer2d
from soccer2d import render
from soccer2d.config import PitchConfig
from soccer2d.scenarios import SCENARIOS, get_scenario, place
from soccer2d.state import WorldState

PITCH = PitchConfig()


def _hex(c: str) -> np.ndarray:
    return np.array([int(c[k:k + 2], 16) for k in (1, 3, 5)])


def _scene(n_envs: int = 1):
    """academy_3_vs_1 at its start, in a batch of ``n_envs``."""
    scen = get_scenario("academy_3_vs_1")
    roster = scen.roster()
    state = WorldState.zeros(n_envs, roster.n_players)
    place(state, scen, np.ones(n_envs, dtype=bool))
    return state, roster


def _free_ball_scene(ball=(10.0, -20.0), air=0.0):
    """Players at their homes, the ball free at ``ball`` far from everyone."""
    state, roster = _scene()
    state.ball_owner[:] = -1
    state.ball_pos[0] = ball
    state.ball_air[0] = air
    return state, roster


# --- geometry -------------------------------------------------------------------

def test_view_extent_default_pitch():
    # 105 x 68 m pitch, VIEW_PAD 4 m each side, caption strip 5 m on top:
    # x in [-52.5 - 4, 52.5 + 4], y in [-34 - 4, 34 + 4 + 5].
    assert render.view_extent(PITCH) == (-56.5, 56.5, -38.0, 43.0)


def test_world_to_pixel_hand_computed():
    # View 113 m x 81 m on a (162, 226) image: exactly 2 px per metre on both axes.
    # col = (x + 56.5) * 2, row = (43 - y) * 2.
    pts = np.array([[0.0, 0.0], [52.5, 34.0], [-52.5, -34.0], [-56.5, 43.0]])
    got = render.world_to_pixel(pts, PITCH, (162, 226, 3))
    want = np.array([[86.0, 113.0],    # centre spot: row (43 - 0) * 2, col 56.5 * 2
                     [18.0, 218.0],    # upper right corner flag: (43 - 34) * 2, (52.5 + 56.5) * 2
                     [154.0, 8.0],     # lower left corner flag: (43 + 34) * 2, (-52.5 + 56.5) * 2
                     [0.0, 0.0]])      # top-left corner of the view
    np.testing.assert_allclose(got, want)


def test_world_to_pixel_rejects_bad_shapes():
    with pytest.raises(ValueError, match=r"\(\.\.\., 2\)"):
        render.world_to_pixel(np.zeros(3), PITCH, (10, 10))
    with pytest.raises(ValueError, match="image_shape"):
        render.world_to_pixel(np.zeros(2), PITCH, (10,))


def test_image_size_hand_computed():
    # W = round(8 in * 80 dpi) = 640; H = round(640 * 81 / 113) = round(458.76) = 459.
    assert render.image_size(PITCH, 80) == (459, 640)
    # W = 480; H = round(480 * 81 / 113) = round(344.07) = 344.
    assert render.image_size(PITCH, 60) == (344, 480)


# --- frames ----------------------------------------------------------------------

def test_render_rgb_shape_dtype_and_green():
    state, roster = _scene()
    img = render.render_rgb(state, roster, PITCH)
    assert img.shape == render.image_size(PITCH) + (3,)
    assert img.dtype == np.uint8
    r, g, b = (img[..., k].astype(int) for k in range(3))
    green = (g > r + 20) & (g > b + 20)
    assert green.mean() > 0.6          # mostly grass, but not blank
    assert img.std() > 10              # there are lines and players on it


def test_ball_is_white_where_the_mapping_says():
    state, roster = _free_ball_scene(ball=(10.0, -20.0))
    img = render.render_rgb(state, roster, PITCH, dpi=80)
    row, col = render.world_to_pixel(state.ball_pos[0], PITCH, img.shape).astype(int)
    patch = img[row - 1:row + 2, col - 1:col + 2].astype(int)
    assert patch.min() > 220                                     # white ball
    row2, col2 = render.world_to_pixel(state.ball_pos[0] + [4.0, 0.0], PITCH, img.shape).astype(int)
    px = img[row2, col2].astype(int)
    assert px[1] > px[0] + 20 and px[1] > px[2] + 20             # 4 m away: grass


def test_players_are_drawn_in_team_colours_at_their_positions():
    state, roster = _free_ball_scene()
    img = render.render_rgb(state, roster, PITCH, dpi=80)
    for p in range(roster.n_players):
        # 1 m behind the player (his facing is along +-x), inside the 1.6 m disc,
        # clear of the number and the facing tick.
        back = state.pos[0, p] - state.facing[0, p] * 1.0
        row, col = render.world_to_pixel(back, PITCH, img.shape).astype(int)
        keeper = roster.role[p] == 0
        colour = (render.KEEPER_COLOURS if keeper else render.TEAM_COLOURS)[roster.team[p]]
        assert np.abs(img[row, col].astype(int) - _hex(colour)).max() < 40, (p, img[row, col])


def test_airborne_ball_is_drawn_bigger():
    def white_pixels(air):
        state, roster = _free_ball_scene(ball=(10.0, -20.0), air=air)
        img = render.render_rgb(state, roster, PITCH, dpi=80)
        row, col = render.world_to_pixel([10.0, -20.0], PITCH, img.shape).astype(int)
        win = img[row - 30:row + 10, col - 20:col + 20]
        return int((win.min(axis=-1) > 220).sum())
    assert white_pixels(12.0) > 1.5 * white_pixels(0.0)


def test_render_is_deterministic_and_updates_every_artist():
    state, roster = _scene(n_envs=2)
    state.ball_owner[1] = -1
    state.ball_pos[1] = (20.0, 10.0)
    state.ball_air[1] = 6.0
    state.pos[1, 0] = (-20.0, -25.0)
    state.score[1] = (2, 1)
    state.step[1] = 123
    a = render.render_rgb(state, roster, PITCH, 0)
    b = render.render_rgb(state, roster, PITCH, 1)
    a2 = render.render_rgb(state, roster, PITCH, 0)
    assert a.tobytes() == a2.tobytes()      # nothing left over from env 1's frame
    assert a.tobytes() != b.tobytes()
    fresh = render.Renderer(roster, PITCH, render.DEFAULT_DPI).rgb(state, 1)
    assert fresh.tobytes() == b.tobytes()   # the cached figure equals a new one


def test_bad_inputs_raise_with_the_allowed_range():
    state, roster = _scene(n_envs=2)
    with pytest.raises(ValueError, match=r"\[0, 2\)"):
        render.render_rgb(state, roster, PITCH, env_index=2)
    with pytest.raises(ValueError, match=r"\[0, 2\)"):
        render.render_rgb(state, roster, PITCH, env_index=-1)
    with pytest.raises(TypeError, match="env_index"):
        render.render_rgb(state, roster, PITCH, env_index=0.5)
    other = get_scenario("academy_1_vs_1").roster()
    with pytest.raises(ValueError, match="3 players but the state has 5"):
        render.render_rgb(state, other, PITCH)
    with pytest.raises(ValueError, match="dpi"):
        render.render_rgb(state, roster, PITCH, dpi=0)


def test_draw_on_a_user_axes():
    state, roster = _scene()
    fig = Figure(figsize=(6, 4))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    artists = render.draw(ax, state, roster, PITCH, title="3 v 1", dt=0.1)
    assert ax.get_xlim() == (-56.5, 56.5)
    texts = [a.get_text() for a in artists if hasattr(a, "get_text")]
    assert "3 v 1   blue 0 - 0 red   step 0 (0.0 s)" in texts
    assert set(roster.names) <= set(texts)
    fig.canvas.draw()                      # renders without a display


def test_blitted_frame_equals_a_full_draw():
    # Renderer redraws only the moving artists over a cached pitch; a full draw of
    # the same scene with draw() on an axes filling a same-size figure must give
    # the same pixels, also where players overlap (drawing order of ties).
    state, roster = _scene()
    state.pos[0, 3] = state.pos[0, 1] + [1.0, 0.5]       # CB on top of CM
    state.ball_owner[0] = -1
    state.ball_air[0] = 5.0
    fast = render.render_rgb(state, roster, PITCH, dpi=80)
    size = render.Renderer(roster, PITCH, 80).fig.get_size_inches()
    fig = Figure(figsize=size, dpi=80, facecolor=render.SURROUND)
    canvas = FigureCanvasAgg(fig)
    ax = fig.add_axes((0.0, 0.0, 1.0, 1.0))
    render.draw(ax, state, roster, PITCH)
    ax.set_aspect("auto")
    canvas.draw()
    full = np.asarray(canvas.buffer_rgba())[..., :3]
    np.testing.assert_array_equal(fast, full)


# --- GIFs -------------------------------------------------------------------------

def test_save_gif_round_trip(tmp_path):
    colours = [(200, 30, 30), (30, 200, 30), (30, 30, 200), (0, 0, 0)]
    frames = [np.empty((20, 30, 3), dtype=np.uint8) for _ in colours]
    for f, c in zip(frames, colours):
        f[:] = c
        f[5:8, 10:20] = 255                # a white bar on each
    path = render.save_gif(frames, tmp_path / "x.gif", fps=5)
    with Image.open(path) as im:
        assert im.format == "GIF"
        assert im.n_frames == 4
        assert im.size == (30, 20)
        assert im.info["duration"] == 200  # 1000 ms / 5 fps
        for k, f in enumerate(frames):     # 5 colours in a 64-colour palette: exact
            im.seek(k)
            np.testing.assert_array_equal(np.asarray(im.convert("RGB")), f)


def test_save_gif_validates_frames(tmp_path):
    ok = np.zeros((8, 8, 3), dtype=np.uint8)
    with pytest.raises(ValueError, match="at least one"):
        render.save_gif([], tmp_path / "a.gif")
    with pytest.raises(ValueError, match="same shape"):
        render.save_gif([ok, np.zeros((8, 9, 3), dtype=np.uint8)], tmp_path / "a.gif")
    with pytest.raises(ValueError, match=r"uint8 array \(H, W, 3\)"):
        render.save_gif([ok.astype(float)], tmp_path / "a.gif")
    with pytest.raises(ValueError, match="fps"):
        render.save_gif([ok], tmp_path / "a.gif", fps=0)


# --- episodes -----------------------------------------------------------------------

def _no_agents(obs):
    return np.zeros((1, 0), dtype=np.int64)


@pytest.mark.parametrize("autoreset, every, n_frames", [
    (False, 1, 6),   # reset + steps 1..5 (step 5 is the final state)
    (False, 2, 4),   # reset, 2, 4, final 5
    (True, 1, 5),    # reset + 1..4; after step 5 the env is already reset
    (True, 2, 3),    # reset, 2, 4 (= the state before the last step)
])
def test_record_episode_frames(autoreset, every, n_frames):
    env = soccer2d.make_vec("academy_3_vs_1", 1, seed=0, controlled=(), time_limit=5,
                            autoreset=autoreset)
    out = render.record_episode(env, _no_agents, 50, None, every=every, dpi=30)
    assert out["steps"] == 5 and out["ended"] and not out["terminated"]   # the time limit
    assert len(out["frames"]) == n_frames
    assert out["path"] is None


def test_record_episode_writes_gif_and_stops_at_max_steps(tmp_path):
    env = soccer2d.make_vec("academy_3_vs_1", 1, seed=0, controlled=(), autoreset=False)
    out = render.record_episode(env, _no_agents, 3, tmp_path / "e.gif", every=2, dpi=30)
    assert out["steps"] == 3 and not out["ended"]
    with Image.open(tmp_path / "e.gif") as im:
        assert im.n_frames == 3            # reset, step 2, step 3 (the limit)
    with pytest.raises(ValueError, match="max_steps"):
        render.record_episode(env, _no_agents, 0)


# --- command line ---------------------------------------------------------------------

def _cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "soccer2d", *args], capture_output=True,
                          text=True, timeout=120, cwd=cwd)


def test_cli_play_writes_a_gif(tmp_path):
    out = tmp_path / "tmp.gif"
    res = _cli("play", "academy_1_vs_1", "--policy", "bots", "--steps", "20", "--out", str(out))
    assert res.returncode == 0, res.stderr
    steps = int(re.search(r"(\d+) steps", res.stdout).group(1))
    assert 1 <= steps <= 20
    with Image.open(out) as im:
        assert im.format == "GIF"
        assert im.n_frames == steps + 1    # the reset state and one frame per step
        assert im.size == (480, 344)       # --dpi 60 default: see test_image_size_hand_computed


def test_cli_play_random_in_process(tmp_path, capsys):
    from soccer2d.__main__ import main
    out, png = tmp_path / "r.gif", tmp_path / "r.png"
    assert main(["play", "academy_3_vs_1", "--policy", "random", "--steps", "6", "--seed", "3",
                 "--every", "3", "--dpi", "30", "--out", str(out), "--png", str(png)]) == 0
    line = capsys.readouterr().out
    assert str(out) in line and "score" in line
    with Image.open(png) as im:
        assert im.format == "PNG" and im.size == (240, 172)


def test_cli_list_prints_every_scenario():
    res = _cli("list")
    assert res.returncode == 0, res.stderr
    for name in SCENARIOS:
        assert name in res.stdout


def test_cli_bad_scenario_exits_2_and_lists_the_names():
    res = _cli("play", "no_such_drill")
    assert res.returncode == 2
    assert "no_such_drill" in res.stderr
    for name in SCENARIOS:
        assert name in res.stderr


def test_cli_help():
    res = _cli("play", "--help")
    assert res.returncode == 0
    assert "--policy" in res.stdout and "--steps" in res.stdout


# --- property: the picture is local -------------------------------------------------------

_coord = st.tuples(st.floats(-50.0, 50.0), st.floats(-32.0, 32.0))


@settings(max_examples=25, deadline=None)
@given(a=_coord, b=_coord)
def test_moving_the_ball_changes_pixels_only_around_it(a, b):
    # A free grounded ball moved from a to b: every changed pixel lies within the
    # ball's drawn radius (plus 2 px of antialiasing) of a or b, and the ball is
    # white at b. Players stay at their homes; keep the ball 3 m clear of them.
    state, roster = _free_ball_scene(ball=a)
    for p in (a, b):
        assume(np.hypot(*(state.pos[0] - np.array(p)).T).min() >= 3.0)
    img_a = render.render_rgb(state, roster, PITCH, dpi=80)
    state.ball_pos[0] = b
    img_b = render.render_rgb(state, roster, PITCH, dpi=80)
    px_per_m = img_b.shape[1] / 113.0
    reach = render.BALL_RADIUS * px_per_m + 2.0
    rows, cols = np.nonzero((img_a != img_b).any(axis=-1))
    changed = np.stack([rows + 0.5, cols + 0.5], axis=-1)
    near = np.zeros(len(changed), dtype=bool)
    for p in (a, b):
        centre = render.world_to_pixel(np.array(p), PITCH, img_b.shape)
        near |= np.hypot(*(changed - centre).T) <= reach
    assert near.all()
    r, c = render.world_to_pixel(np.array(b), PITCH, img_b.shape).astype(int)
    assert img_b[r, c].min() > 220
