"""Tests of brakecalc.synthetic: the packaged sample record is what its generator makes."""

import numpy as np

from brakecalc.fileio.rigdata import read_rig_data
from brakecalc.synthetic import SAMPLE_CHANGES, SAMPLE_RIG_DATA, sample_rig_frame


def test_the_packaged_sample_is_its_generator_output_and_says_it_is_simulated():
    made, meta = sample_rig_frame()
    packaged = read_rig_data(SAMPLE_RIG_DATA)
    assert list(packaged.data.columns) == list(made.columns)
    for column in made.columns:
        np.testing.assert_allclose(packaged.data[column].to_numpy(float),
                                   made[column].to_numpy(float), atol=1e-9, err_msg=column)
    assert meta["simulated"] is True and meta["notes"].startswith("SIMULATED DATA")
    assert all(path in meta["notes"] for path in SAMPLE_CHANGES)
