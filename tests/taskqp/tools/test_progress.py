"""The progress bar on a non-TTY stream."""

import io

from taskqp.tools.progress import ProgressBar


def test_progress_prints_one_line_per_tenth_and_no_early_eta():
    """A non-TTY stream gets about one line per tenth; the ETA appears only from 5 %."""
    stream = io.StringIO()
    bar = ProgressBar(stream=stream)
    for done in range(1, 101):
        bar(done, 100, "run")
    lines = stream.getvalue().splitlines()
    assert 10 <= len(lines) <= 11 and lines[-1].startswith("run [" + "#" * 30 + "] 100/100")
    bar2 = ProgressBar(stream=io.StringIO())
    bar2(1, 100, "x")
    assert "eta   --" in bar2.stream.getvalue()
