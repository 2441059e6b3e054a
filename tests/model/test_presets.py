"""The preset loader (model/presets.py): built-in presets, sources, extending TOML files, errors."""
import pytest

from seatdyn.errors import ParameterError
from seatdyn.model.params import FIELDS
from seatdyn.model.presets import list_presets, load_preset, preset_sources

PRESETS = ("mannequin", "mannequin-headless", "mannequin-headless-baseline", "mannequin-headless-adjusted",
           "male50")


def test_builtin_presets_listed_and_valid():
    names = list_presets()
    assert set(PRESETS) <= set(names)
    for n in PRESETS:
        assert names[n], f"{n} has no description"
        load_preset(n).validate()


def test_every_value_has_a_source():
    for n in PRESETS:
        src = preset_sources(n)
        missing = [f for f in FIELDS if not src.get(f)]
        assert not missing, f"{n}: no source for {missing}"


def test_unknown_preset_lists_choices():
    with pytest.raises(ParameterError, match="valid presets: .*mannequin-headless-baseline"):
        load_preset("no-such-preset")


def test_preset_file_extends_and_rejects_unknown(tmp_path):
    f = tmp_path / "mine.toml"
    f.write_text('[meta]\nextends = "mannequin-headless-baseline"\n[values]\nk1 = 30000.0\ndelta = 0.05\n')
    p = load_preset(str(f))
    assert p.k1 == 30000.0 and p.n_dof == 6 and p.k3 == pytest.approx(30722, rel=1e-3)
    g = tmp_path / "child.toml"
    g.write_text('[meta]\nextends = "mine.toml"\n[values]\nks = 1.0e4\n')
    assert load_preset(str(g)).k1 == 30000.0
    bad = tmp_path / "bad.toml"
    bad.write_text('[meta]\nextends = "mannequin"\n[values]\nk9 = 1.0\n')
    with pytest.raises(ParameterError, match="unknown parameter 'k9'"):
        load_preset(str(bad))
    with pytest.raises(ParameterError, match="does not exist"):
        load_preset(str(tmp_path / "missing.toml"))


def test_the_loader_names_stay_importable_from_params():
    """``from seatdyn.model.params import load_preset`` (about 80 import sites) is the loader itself."""
    from seatdyn.model import params, presets

    for name in ("load_preset", "list_presets", "preset_sources"):
        assert getattr(params, name) is getattr(presets, name)
    with pytest.raises(AttributeError, match="no_such_name"):
        params.no_such_name  # noqa: B018


def test_gravity_tables_of_an_edited_preset_file_are_read_again(tmp_path):
    """The parsed [gravity] tables are kept per file version: an edit (new size or time) is seen at once."""
    import os

    from seatdyn.model.gravity import gravity_settings

    f = tmp_path / "seat.toml"
    f.write_text('[meta]\nextends = "mannequin-headless-baseline"\n[gravity]\ng = 9.0\n')
    assert gravity_settings(str(f))[0].gravity == 9.0
    f.write_text('[meta]\nextends = "mannequin-headless-baseline"\n[gravity]\ng = 1.625\n')
    st = os.stat(f)
    os.utime(f, ns=(st.st_atime_ns, st.st_mtime_ns + 1_000_000))  # even within the clock's resolution
    assert gravity_settings(str(f))[0].gravity == 1.625
