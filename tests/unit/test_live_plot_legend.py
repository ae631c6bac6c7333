"""The live charts' legends show each line's style in its label (uPlot's legend markers draw the
colour only): wherever a chart holds more than one style, every label carries its line's glyph, and
no two styles share one."""

from web.plots import STYLE_GLYPH, PlotSpec, _series


def _lines(series):
    return [s for s in series[1:] if s["label"] != "live change"]  # the time axis and the event spikes aside


def test_side_by_side_labels_show_solid_dashed_dotted_and_dash_dot():
    spec = PlotSpec(("baseline", "adaptive_neuro"), 3, (0.5, 6.0), None, False)
    lines = _lines(_series(spec, ("m_bar x", "m_bar y"), "true m0", ("m_min (bound)", "m_max (bound)")))
    styles = {s.get("dash") for s in lines}
    assert len(styles) == 4  # solid (first run), dashed (second), dotted (truth), dash-dot (bounds)
    for s in lines:
        assert STYLE_GLYPH[s.get("dash")] in s["label"], s["label"]
        others = [g for d, g in STYLE_GLYPH.items() if d != s.get("dash")]
        assert not any(g in s["label"] for g in others), s["label"]
    # The second run's lines say which run they are, beside the style.
    assert all("adaptive-neuro" in s["label"] for s in lines if s.get("dash") == (6.0, 4.0))


def test_a_chart_of_one_style_keeps_plain_labels():
    spec = PlotSpec(("baseline",), 3, None, None, False)
    lines = _lines(_series(spec, ("x", "y", "z")))
    assert [s["label"] for s in lines] == ["x", "y", "z"]
    assert len(set(STYLE_GLYPH.values())) == len(STYLE_GLYPH)
