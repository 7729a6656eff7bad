"""A printer axis from accelerometer captures to firmware settings: identify, recommend, configure.

Run: python examples/07_printer_axis.py [DIR]   (writes the captures and the plant file to DIR, default a temporary folder)

The captures are synthetic, so the truth is known: the x axis has two modes,
42 Hz at ζ = 0.07 and 105 Hz at ζ = 0.05, sampled by an ADXL345 at 3200 Hz
and written exactly as Klipper writes them (``#time,accel_x,accel_y,accel_z``,
``%.6f``, mm/s^2, gravity on z).

1. A shake test: the axis driven by broadband force for 60 s.  The default
   method sees a sustained response and reads the modes from the spectrum.
2. A ring-down: the axis stops after a move and rings for 1.5 s.  The default
   method sees the decay and fits damped sinusoids to it.
3. The ring-down's modes, written as a modal plant file (in mm), are the
   machine every profile family is ranked on for a 100 mm move at
   5000 mm/s^2: the fastest within 5 % of the bang-bang's residual over ±10 %
   of each mode wins, and a shaper the firmware runs is printed as
   Klipper's ``[input_shaper]`` block (and Marlin's ``M593`` line for ZV).
   Klipper runs one shaper per axis, so the recommendation is made for the
   dominant mode as well.
"""

import sys
import tempfile
from pathlib import Path

import numpy as np

from flexshape.identify import forced_response, free_decay, identify, write_klipper_raw
from flexshape.plants.loading import load_plant
from flexshape.plants.modal import ModalPlant
from flexshape.study import firmware_text, recommend

FS = 3200.0
TRUTH_HZ, TRUTH_ZETA = [42.0, 105.0], [0.07, 0.05]
out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp())
out.mkdir(parents=True, exist_ok=True)


def three_axes(x: np.ndarray, seed: int) -> np.ndarray:
    """x as measured, y with a little cross-talk, z with gravity; 20 mm/s^2 of sensor noise on each."""
    rng = np.random.default_rng(seed)
    return np.column_stack([x, 0.05 * x, np.full(x.size, 9806.65)]) + rng.normal(0.0, 20.0, (x.size, 3))


def report(title: str, path: Path):
    result = identify(path, band_hz=(10.0, 200.0), max_modes=2)
    print(f"{title}: {path.name}")
    print(f"  {result}")
    for mode, f, zeta in zip(result.modes, TRUTH_HZ, TRUTH_ZETA, strict=False):
        print(
            f"  {mode.frequency_hz:7.2f} ± {mode.frequency_uncertainty_hz:.2f} Hz (truth {f:g})"
            f"   ζ = {mode.zeta:.4f} ± {mode.zeta_uncertainty:.4f} (truth {zeta:g})"
        )
    print(f"  {result.modes_object()}")
    print()
    print(result.to_toml("printer_x"))
    return result


shake = 1500.0 * forced_response(TRUTH_HZ, TRUTH_ZETA, fs=FS, duration_s=60.0, gains=[1.0, 0.7], seed=7).channels["a"]
t = 1520.0 + np.arange(shake.size) / FS  # Klipper's times are the printer's clock
report("shake test", write_klipper_raw(out / "raw_data_x_shake.csv", t, three_axes(shake, 1), stats="#adxl345 synthetic"))

ring = free_decay(TRUTH_HZ, TRUTH_ZETA, [3000.0, 1200.0], fs=FS, duration_s=1.5, phases=[0.3, 2.0], seed=8).channels["a"]
t = 1600.0 + np.arange(ring.size) / FS
ringdown = report("ring-down", write_klipper_raw(out / "raw_data_x_ringdown.csv", t, three_axes(ring, 2), stats="#adxl345 synthetic"))

# the identified axis as a plant file, in mm: a 100 mm move at 5000 mm/s^2
plant_file = out / "printer_x.toml"
plant_file.write_text(ringdown.to_toml("printer_x").replace('kind = "modal"', 'kind = "modal"\ndistance = 100.0\nlength_unit = "mm"'))
FAMILIES = ["bang-bang", "s-curve", "zv", "mzv", "zvd", "ei", "2hump-ei", "3hump-ei"]


def ranking(title: str, plant) -> None:
    rec = recommend(plant, 5000.0, families=FAMILIES, residual_limit=5.0, uncertainty=0.1)
    print(f"{title}: {rec}")
    for r in rec.ranking:
        flag = "" if r.within_limit else "   over the limit"
        print(f"  {r.family:9s} {r.total_move_time:.4f} s   {r.worst_residual_percent:6.2f} % worst within ±10 %{flag}")
    choice = rec.firmware_choice
    if choice is not None:
        print(f"\nfastest firmware shaper: {choice.family}\n{firmware_text(choice)}\n")


ranking("both modes", load_plant(plant_file))
main = max(ringdown.modes, key=lambda m: abs(m.amplitude))
ranking(
    f"the dominant mode, {main.frequency_hz:.1f} Hz", ModalPlant.from_hz([main.frequency_hz], main.zeta, distance=100.0, length_unit="mm")
)
