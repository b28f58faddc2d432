"""Train model files: loading, validation errors, derived arrays."""

import numpy as np
import pytest

from coaster_exudyn.errors import InputError
from coaster_exudyn.train import Train

from conftest import MODEL_FILES, ROOT, file_id

MODELS = ROOT / "models"


@pytest.mark.parametrize("path", MODEL_FILES, ids=file_id)
def test_registered_models_load(path):
    import tomllib
    train = Train.from_file(path)
    # name and car count as the file states them (each file is its own registry entry)
    declared = tomllib.loads(path.read_text())["train"]
    assert train.name == declared["name"] == path.stem
    n_cars = train.n_cars
    assert n_cars == declared["n_cars"]
    assert len(train.wheel_table()) == 6 * train.n_bogies
    assert len(train.wheel_labels) == 6 * train.n_bogies
    assert len(train.body_names()) == 3 * (n_cars + 1)


def test_total_mass_is_sum_of_parts():
    train = Train.from_file(MODELS / "default.toml")
    wheels = train.wheel_table().mass.sum()
    bogie_frames = (train.n_cars + 1) * sum(b.mass for b in train.bogie_types.values())
    expected = train.front_axle.mass + train.n_cars * (600.0 + 4 * 75.0) + bogie_frames + wheels
    # exact sum of the same floats in another order: only rounding differs
    assert train.total_mass == pytest.approx(expected, rel=1e-12)


def test_wheel_centres_at_rolling_distance_from_rail_axis():
    """Nominal configuration: |wheel centre - rail axis| = R_w + R_rail (no penetration)."""
    train = Train.from_file(MODELS / "default.toml")
    wt = train.wheel_table()
    # kingpin + rail_point is the rail axis point in car axes; wheel centre in car
    # axes = kingpin + centre (bogie axes aligned with the car nominally)
    radial = wt.center[:, 1:] - wt.rail_point[:, 1:]
    dist = np.linalg.norm(radial, axis=1)
    # the file stores 4 decimals of mm-level values: exact to float rounding
    np.testing.assert_allclose(dist, wt.radius + train.rail.rail_radius, atol=1e-12)
    for code, axis_index in ((0, 1), (1, 2), (2, 1)):
        sel = wt.type_code == code
        np.testing.assert_allclose(np.abs(wt.axis[sel, axis_index]), 1.0, atol=0)


def _write_variant(tmp_path, old, new):
    text = (MODELS / "default.toml").read_text()
    assert old in text, old
    path = tmp_path / "bad.toml"
    path.write_text(text.replace(old, new, 1))
    return path


def test_unknown_key_names_file_and_key(tmp_path):
    path = _write_variant(tmp_path, "chassis_mass = 600.0", "chassis_mass = 600.0\nchasis_colour = 3.0")
    with pytest.raises(InputError) as err:
        Train.from_file(path)
    assert err.value.where == "car.chasis_colour"
    assert err.value.source == str(path)
    assert "bad.toml" in str(err.value)


def test_misspelt_key_is_unknown_not_the_missing_key_it_replaced(tmp_path):
    # a typo of a required key: the unknown key is named, not the missing one
    path = _write_variant(tmp_path, "mass = 4.5", "masss = 4.5")
    with pytest.raises(InputError) as err:
        Train.from_file(path)
    assert err.value.where == "wheel_types.running.masss", str(err.value)
    assert "unknown key 'masss'" in str(err.value) and "'mass'" in str(err.value)
    path = _write_variant(tmp_path, "chassis_mass = 600.0", "chasis_mass = 600.0")
    with pytest.raises(InputError) as err:
        Train.from_file(path)
    assert err.value.where == "car.chasis_mass", str(err.value)
    path = _write_variant(tmp_path, "[wheel_types.side]", "[wheel_types.sides]")
    with pytest.raises(InputError) as err:
        Train.from_file(path)
    assert err.value.where == "wheel_types.sides", str(err.value)


def test_negative_mass_names_key_and_range(tmp_path):
    path = _write_variant(tmp_path, "chassis_mass = 600.0", "chassis_mass = -600.0")
    with pytest.raises(InputError) as err:
        Train.from_file(path)
    assert err.value.where == "car.chassis_mass"
    assert "out of range" in str(err.value)


def test_misplaced_wheel_is_rejected(tmp_path):
    path = _write_variant(tmp_path, "center = [0.22, 0.0, -0.1196]", "center = [0.22, 0.0, -0.1296]")
    with pytest.raises(InputError) as err:
        Train.from_file(path)
    assert err.value.where == "bogie_types.left.wheels[0].center"


def test_check_track_compares_rail_geometry():
    train = Train.from_file(MODELS / "default.toml")

    class _Rails:
        gauge = train.rail.gauge + 0.0005
        rail_radius = train.rail.rail_radius
        rail_offset = train.rail.rail_offset

    train.check_track(_Rails())  # 0.5 mm is inside the 1 mm tolerance
    _Rails.gauge = train.rail.gauge + 0.002
    with pytest.raises(InputError) as err:
        train.check_track(_Rails())
    assert err.value.where == "rail.gauge"


def test_train_pickles_for_worker_processes():
    """Exudyn models cannot be pickled, so workers rebuild them from a pickled Train."""
    import pickle

    train = Train.from_file(MODELS / "long.toml")
    clone = pickle.loads(pickle.dumps(train))
    assert clone.total_mass == train.total_mass
    np.testing.assert_array_equal(clone.wheel_table().center, train.wheel_table().center)


# -- issue 11: the model file is the only source of a model's parameters ------

def _contact_arrays(train, track):
    """The contact kernel's tables for ``train`` (one host per bogie: the layout
    does not matter for the per-wheel law columns checked here)."""
    from coaster_exudyn.real.contact_model import build_contact_arrays
    nb = train.n_bogies
    return build_contact_arrays(
        track, train, host_of_bogie=np.arange(nb), host_offsets=6 * np.arange(nb),
        bogie_pose_in_host=[(np.zeros(3), np.eye(3))] * nb,
        spin_index=-np.ones(len(train.wheel_table()), np.int64), s_b0=np.full(nb, 20.0))


@pytest.mark.parametrize("model", sorted(p.stem for p in MODELS.glob("*.toml")))
def test_kernel_contact_constants_are_the_train_files(model):
    """Every law value the contact kernel sees comes from the model file: no
    module constant (hertz's 40 MPa / 0.48 tread, 0.0635 m rail; polach's
    mu0 = 0.4, A = 1) reaches it, and e = c_rr R_w (one rolling resistance)."""
    from coaster_exudyn.contact import kernel as contact_kernel
    from coaster_exudyn.contact.kernel import (
        WHEEL_DAMPING, WHEEL_EXPONENT, WHEEL_POLACH_A, WHEEL_POLACH_B, WHEEL_POLACH_KA,
        WHEEL_POLACH_KS, WHEEL_POLACH_MU0, WHEEL_PRELOAD, WHEEL_ROLLING_OFFSET, WHEEL_STIFFNESS)
    from coaster_exudyn.contact.hertz import combined_elastic_constants
    from coaster_exudyn.contact.polach import REFERENCE_SETS
    from coaster_exudyn.schema import read_extending
    from coaster_exudyn.tracks import Track

    path = MODELS / f"{model}.toml"
    raw = read_extending(path)[0]      # the file's values with those of the file it extends
    train = Train.from_file(path)
    rail = raw["rail"]
    track = Track.straight(100.0, gauge=rail["gauge"], rail_radius=rail["rail_radius"],
                           rail_offset=rail["rail_offset"])
    ca = _contact_arrays(train, track)
    mat = raw["materials"]
    e_star, g, nu = combined_elastic_constants(mat["tread_youngs_modulus"], mat["tread_poisson_ratio"],
                                               mat["rail_youngs_modulus"], mat["rail_poisson_ratio"])
    # exact: the same floats through the same code, no other source may enter
    assert ca.opt[contact_kernel.OPT_RAIL_RADIUS] == rail["rail_radius"]
    np.testing.assert_array_equal(ca.wheel_params[:, contact_kernel.WHEEL_E_STAR], e_star)
    np.testing.assert_array_equal(ca.wheel_params[:, contact_kernel.WHEEL_SHEAR_MODULUS], g)
    for w, (_, _, kind, _) in enumerate(train.wheel_labels):
        table = raw["wheel_types"][kind]
        base = REFERENCE_SETS[table["polach"]] if "polach" in table else None
        for key, col in (("mu0", WHEEL_POLACH_MU0), ("A", WHEEL_POLACH_A),
                         ("B", WHEEL_POLACH_B), ("kA", WHEEL_POLACH_KA),
                         ("kS", WHEEL_POLACH_KS)):
            assert ca.wheel_params[w, col] == table.get(key, getattr(base, key, None)), (kind, key)
        # each law value in its own column: eq. (1)'s exponent and eq. (2)'s
        # preload both from the file, whichever law the wheel's type applies
        for key, col in (("k", WHEEL_STIFFNESS), ("c", WHEEL_DAMPING),
                         ("exponent", WHEEL_EXPONENT), ("delta_0", WHEEL_PRELOAD)):
            assert ca.wheel_params[w, col] == table[key], (kind, key)
        assert (ca.wheel_params[w, WHEEL_ROLLING_OFFSET]
                == table["rolling_resistance"] * table["radius"])


def test_rail_radius_checked_equal_with_file_and_key():
    """The kernel measures penetration against the track's rail radius, the
    train file places its wheels with its own: 0.5 mm apart was accepted
    before (1 mm tolerance), a false 0.5 mm penetration of every wheel."""
    train = Train.from_file(MODELS / "default.toml")
    from coaster_exudyn.tracks import Track
    track = Track.straight(10.0, gauge=train.rail.gauge, rail_radius=train.rail.rail_radius + 5e-4,
                           rail_offset=train.rail.rail_offset)
    with pytest.raises(InputError) as err:
        train.check_track(track)
    assert err.value.where == "rail.rail_radius"
    assert err.value.source.endswith("default.toml") and "rail_radius" in err.value.detail


def test_both_rolling_resistance_forms_is_an_error(tmp_path):
    path = _write_variant(tmp_path, "rolling_resistance = 0.012 ",
                          "rolling_offset = 0.0013\nrolling_resistance = 0.012 ")
    with pytest.raises(InputError) as err:
        Train.from_file(path)
    # the error sits at the second form and names both
    assert err.value.where == "wheel_types.running.rolling_offset"
    assert "only one of rolling_resistance (c_rr [-]) and rolling_offset (e [m])" in str(err.value)


def test_rolling_offset_alone_gives_the_coefficient(tmp_path):
    path = _write_variant(tmp_path, "rolling_resistance = 0.012 ", "rolling_offset = 0.0013 ")
    wt = Train.from_file(path).wheel_types["running"]
    # c_rr = e / R_w and back: two roundings of a double
    assert wt.rolling_resistance == pytest.approx(0.0013 / 0.105, rel=1e-15)
    assert wt.rolling_offset == pytest.approx(0.0013, rel=1e-15)


def test_polach_A_zero_rejected_from_the_train_file_with_range(tmp_path):
    """The train file accepted A = 0 while PolachParameters rejected it."""
    path = _write_variant(tmp_path, "mu0 = 0.6                     # [-] replaces",
                          "A = 0.0\nmu0 = 0.6  # replaces")
    with pytest.raises(InputError) as err:
        Train.from_file(path)
    assert err.value.where == "wheel_types.running.A"
    assert "out of range (0, 1] [-]" in str(err.value)


def test_polach_reference_set_by_name(tmp_path):
    from coaster_exudyn.contact.polach import POLACH_STEEL_DRY
    path = _write_variant(tmp_path, "mu0 = 0.6                     # [-] replaces", "#")
    assert Train.from_file(path).wheel_types["running"].polach == POLACH_STEEL_DRY
    path = _write_variant(tmp_path, 'polach = "steel_dry"          #', 'polach = "steel_dri" #')
    with pytest.raises(InputError, match="steel_wet") as err:
        Train.from_file(path)
    assert err.value.where == "wheel_types.running.polach"


def test_unknown_wheel_type_key_names_file_and_dotted_key(tmp_path):
    path = _write_variant(tmp_path, "mu0 = 0.6                     # [-] replaces",
                          "mu_0 = 0.6  # replaces")
    with pytest.raises(InputError) as err:
        Train.from_file(path)
    assert err.value.source == str(path) and err.value.where == "wheel_types.running.mu_0"


def test_replace_on_wheel_types_is_validated():
    """Overrides by dataclasses.replace (tests, scripts) go through validation."""
    import dataclasses
    wt = Train.from_file(MODELS / "default.toml").wheel_types
    with pytest.raises(InputError, match="kS <= kA"):
        dataclasses.replace(wt["side"], polach=dataclasses.replace(wt["side"].polach, kA=0.2))
    with pytest.raises(InputError) as err:
        dataclasses.replace(wt["running"], k=-1.0)
    assert err.value.where == "wheel_types.running.k"
    with pytest.raises(InputError) as err:
        dataclasses.replace(wt["running"], law="kelvin_voigt")   # the kernel would still use eq. (1)
    assert err.value.where == "wheel_types.running.law"


def test_wheel_type_codes_are_the_kernels():
    from coaster_exudyn.contact import normal
    table = Train.from_file(MODELS / "default.toml").wheel_table()
    kinds = [kind for _, _, kind, _ in Train.from_file(MODELS / "default.toml").wheel_labels]
    codes = {"running": normal.RUNNING, "side": normal.SIDE, "upstop": normal.UPSTOP}
    assert table.type_code.tolist() == [codes[k] for k in kinds]
