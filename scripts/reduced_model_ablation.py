"""What the controller's reduced model is worth: the paper's §5 experiments on the truth
plant with the nominal reduced model (identified valve leakage, Coulomb friction term) and
with the paper's eqs. 9-10 as printed (cross-port leakage R_v only, no friction).

    python scripts/reduced_model_ablation.py [--json FILE]
"""

from __future__ import annotations

import json

from script_help import script_parser

from hydromj.paper.experiments import EXPERIMENTS, run_experiment
from hydromj.paper.metrics import contact, tracking
from hydromj.sim import load_scene


def main() -> None:
    parser = script_parser(__doc__)
    parser.add_argument("--json", help="also write the numbers here")
    args = parser.parse_args()
    leakage_rv = load_scene("free_space").actuator.params.leakage_m3_per_s_pa
    variants = {
        "nominal": {},
        "paper eqs. 9-10": {"friction_torque_nm": 0.0, "leakage_m3_per_s_pa": leakage_rv},
    }
    rows = []
    for exp in EXPERIMENTS:
        if exp.impedance is None:
            continue
        for label, changes in variants.items():
            result = run_experiment(exp, model_changes=changes)
            row = {"experiment": exp.name, "model": label, **tracking(result, 1.0)}
            if exp.scene != "free_space":
                row.update(contact(result))
            rows.append(row)
            print(
                f"{exp.name:18s} {label:16s} max|θ−θ_I| {row['max_error_rad']:.4f} rad, "
                f"settled {row['settled_error_rad']:.4f} rad, "
                f"RMS i_ff/i_fb {row['rms_current_ff_a']:.3f}/{row['rms_current_fb_a']:.3f} A"
                + (
                    f", peak/settled torque {row['peak_torque_nm']:.3f}/"
                    f"{row['settled_torque_nm']:.3f} N·m"
                    if "peak_torque_nm" in row
                    else ""
                ),
                flush=True,
            )
    if args.json:
        with open(args.json, "w") as handle:
            json.dump(rows, handle, indent=2)


if __name__ == "__main__":
    main()
