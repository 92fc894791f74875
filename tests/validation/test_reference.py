"""The reference-data loader: shipped names, a loaded dataset, and named errors for a missing
name, an unreadable file and a file that lacks what a reference holds."""
import numpy as np
import pytest
import xarray as xr

from continuum.dataset import write_dataset
from validation import reference
from validation.reference import CorruptReference, MissingReference, ReferenceDataError


def _reference_like(**drop):
    z = np.linspace(0.0, 0.05, 6)
    ds = xr.Dataset({"phi": ("z", np.linspace(0.6, 0.0, 6)), "u_s": ("z", np.zeros(6)),
                     "u_f": ("z", np.linspace(0.0, 0.5, 6)), "q_star": ("time", [0.01, 0.02])},
                    coords={"z": z, "time": [1.0, 2.0]},
                    attrs={"case": "wwf_bedload", "tau_star": 0.085, "q_star_mean": 0.015,
                           "q_star_standard_error": 0.002})
    for k in drop.get("variables", ()):
        ds = ds.drop_vars(k)
    for k in drop.get("attrs", ()):
        del ds.attrs[k]
    return ds


def test_shipped_folder_lists_only_loadable_datasets():
    for name in reference.list():
        ds = reference.load(name)
        assert ds.attrs["q_star_standard_error"] > 0


def test_load_and_list_a_folder(tmp_path):
    write_dataset(_reference_like(), tmp_path / "wwf_tau0085.nc")
    assert reference.list(tmp_path) == ("wwf_tau0085",)
    ds = reference.load("wwf_tau0085", directory=tmp_path)
    assert ds.attrs["q_star_mean"] == 0.015 and float(ds["phi"][0]) == pytest.approx(0.6)
    assert reference.load("wwf_tau0085.nc", directory=tmp_path).attrs["tau_star"] == 0.085


def test_missing_name_lists_what_is_shipped(tmp_path):
    write_dataset(_reference_like(), tmp_path / "a.nc")
    with pytest.raises(MissingReference, match=r"name = 'b': no such reference dataset; shipped: a"):
        reference.load("b", directory=tmp_path)
    with pytest.raises(MissingReference, match="none yet"):
        reference.load("b", directory=tmp_path / "empty")
    for bad in ("../a", "", ".hidden", 3):
        with pytest.raises(ReferenceDataError, match="name = "):
            reference.load(bad, directory=tmp_path)


def test_corrupt_and_incomplete_files_are_named(tmp_path):
    (tmp_path / "junk.nc").write_bytes(b"\x89HDF garbage")
    with pytest.raises(CorruptReference, match=r"'junk' \(junk.nc\) cannot be read"):
        reference.load("junk", directory=tmp_path)
    write_dataset(_reference_like(variables=["u_f"], attrs=["q_star_mean"]), tmp_path / "part.nc")
    with pytest.raises(CorruptReference, match="lacks u_f, attribute q_star_mean"):
        reference.load("part", directory=tmp_path)
