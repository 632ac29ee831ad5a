"""Renamed control names: the old import path still works for one release, with a warning."""

import pytest

from taskqp.control.references import PoseSegment


def test_references_segment_is_a_deprecated_alias_of_pose_segment():
    """``from taskqp.control.references import Segment`` warns and gives PoseSegment."""
    with pytest.deprecated_call(match="PoseSegment"):
        from taskqp.control.references import Segment
    assert Segment is PoseSegment


def test_unknown_names_still_raise_attribute_error():
    """The module's alias hook does not swallow misspelt names."""
    import taskqp.control.references as references

    with pytest.raises(AttributeError, match="Segmnet"):
        _ = references.Segmnet
