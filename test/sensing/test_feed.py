"""The in-process hand-off of pot volts (vsa_ros.sensing.feed)."""

import pytest

from vsa_ros.sensing.feed import VoltsFeed


def test_every_sink_gets_each_reading_in_the_order_connected():
    feed = VoltsFeed(['a', 'b', 'c'])
    got: list[tuple[str, dict]] = []
    assert not feed.connected
    feed.put({'a': 1.0})                      # nobody connected: nothing to hand over
    feed.connect(lambda v: got.append(('first', dict(v))))
    feed.connect(lambda v: got.append(('second', dict(v))))
    assert feed.connected
    feed.put({'a': 2.5, 'c': 0.5})            # b silent this time: left out, not made up
    assert got == [('first', {'a': 2.5, 'c': 0.5}), ('second', {'a': 2.5, 'c': 0.5})]


def test_a_channel_the_feed_does_not_carry_is_refused_by_name():
    feed = VoltsFeed(['a'])
    feed.connect(lambda v: None)
    with pytest.raises(KeyError, match=r"\['zz'\]: not a channel"):
        feed.put({'a': 1.0, 'zz': 2.0})
