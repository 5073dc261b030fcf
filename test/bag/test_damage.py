"""Damage: how a lost chunk or a damaged record is described."""

from __future__ import annotations

import pytest

from vehicle_sim.bag.damage import Damage


@pytest.mark.parametrize(
    ('damage', 'text'),
    [
        (
            Damage(
                4952, 'CRC mismatch', start_ns=80_000_000, end_ns=110_000_000, message_count=18
            ),
            'corrupted chunk at offset 4952 (CRC mismatch): log time 0.08 .. 0.11 s, '
            '18 messages lost',
        ),
        (
            Damage(71, 'opcode 0x06, unreadable: end of file'),
            'corrupted chunk at offset 71 (opcode 0x06, unreadable: end of file): ? messages lost',
        ),
        (
            Damage(5414, 'opcode 0x36, length 9 > 3 left', chunk=False),
            'corrupted record at offset 5414 (opcode 0x36, length 9 > 3 left)',
        ),
    ],
)
def test_describe(damage: Damage, text: str) -> None:
    assert damage.describe() == text
