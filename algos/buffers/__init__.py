"""Replay buffers the algorithms in ``algos`` train from."""

from algos.buffers.her_sequence_buffer import HerSequenceReplayBuffer
from algos.buffers.sequence_buffer import SequenceReplayBuffer, SequenceSamples

__all__ = ["HerSequenceReplayBuffer", "SequenceReplayBuffer", "SequenceSamples"]
