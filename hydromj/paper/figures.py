"""PNG figures that mirror the paper's Figures 4-10 (needs the optional matplotlib)."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from hydromj.sim import Result


def available() -> bool:
    """Whether matplotlib can be imported (``pip install "hydromj[figures]"``)."""
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        return False
    return True


def write_figures(
    results: Mapping[str, Result], out_dir: Path, wall_angle_rad: float | None
) -> list[Path]:
    """Figures 4-10 of the paper (and the PD comparison) from the reproduction's runs."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    written: list[Path] = []

    def save(fig, name: str) -> None:
        fig.tight_layout()
        path = out_dir / name
        fig.savefig(path, dpi=110)
        plt.close(fig)
        written.append(path)

    steps = {k: r for k, r in results.items() if k.startswith("step_zeta_")}
    if steps:
        fig, ax = plt.subplots(figsize=(6.4, 4))
        for name, r in steps.items():
            zeta = name.removeprefix("step_zeta_")
            line = ax.plot(r["time_s"], r["theta_rad"], label=f"θ, ζ_d = {zeta}")[0]
            ax.plot(r["time_s"], r["theta_imp_rad"], "--", color=line.get_color(), lw=1)
        ax.set(xlabel="time [s]", ylabel="angle [rad]", title="Fig. 4: step response (-- θ_I)")
        ax.legend()
        ax.grid(alpha=0.3)
        save(fig, "fig4_step_response.png")

        fig, ax = plt.subplots(figsize=(6.4, 4))
        for name, r in steps.items():
            zeta = name.removeprefix("step_zeta_")
            ax.plot(r["time_s"], r["theta_rad"] - r["theta_imp_rad"], label=f"ζ_d = {zeta}")
        ax.set(xlabel="time [s]", ylabel="θ − θ_I [rad]", title="Fig. 5: tracking error")
        ax.legend()
        ax.grid(alpha=0.3)
        save(fig, "fig5_step_error.png")

    last = results.get("step_zeta_1.6")
    if last is not None:
        fig = _currents(plt, last, "Fig. 6: valve current, step ζ_d = 1.6")
        save(fig, "fig6_step_currents.png")

    contact = results.get("contact_cycloid")
    if contact is not None:
        t = contact["time_s"]
        fig, ax = plt.subplots(figsize=(6.4, 4))
        ax.plot(t, contact["theta_des_rad"], label="θ_d (cycloid)")
        if wall_angle_rad is not None:
            ax.axhline(wall_angle_rad, color="k", ls=":", label="environment θ_e")
        ax.set(xlabel="time [s]", ylabel="angle [rad]", title="Fig. 7: desired trajectory")
        ax.legend()
        ax.grid(alpha=0.3)
        save(fig, "fig7_desired_trajectory.png")

        fig, ax = plt.subplots(figsize=(6.4, 4))
        ax.plot(t, contact["theta_des_rad"], ":", label="θ_d")
        ax.plot(t, contact["theta_imp_rad"], "--", label="θ_I (impedance)")
        ax.plot(t, contact["theta_rad"], label="θ (truth plant)")
        if wall_angle_rad is not None:
            ax.axhline(wall_angle_rad, color="k", ls=":", lw=0.8)
        ax.set(xlabel="time [s]", ylabel="angle [rad]", title="Fig. 8: collision response")
        ax.legend()
        ax.grid(alpha=0.3)
        save(fig, "fig8_contact_response.png")

        fig, ax = plt.subplots(figsize=(6.4, 4))
        ax.plot(t, -contact["contact_torque_nm"], label="impedance control")
        ax.set(
            xlabel="time [s]",
            ylabel="torque on the environment [N·m]",
            title="Fig. 9: contact torque",
        )
        ax.grid(alpha=0.3)
        save(fig, "fig9_contact_torque.png")

        fig = _currents(plt, contact, "Fig. 10: valve current, contact")
        save(fig, "fig10_contact_currents.png")

    pd = results.get("contact_cycloid_pd")
    if contact is not None and pd is not None:
        fig, ax = plt.subplots(figsize=(6.4, 4))
        ax.plot(contact["time_s"], -contact["contact_torque_nm"], label="impedance control")
        ax.plot(pd["time_s"], -pd["contact_torque_nm"], label="plain PD servo")
        ax.set(
            xlabel="time [s]",
            ylabel="torque on the environment [N·m]",
            title="Impedance control vs plain PD into the wall",
        )
        ax.set_yscale("symlog", linthresh=1.0)
        ax.legend()
        ax.grid(alpha=0.3)
        save(fig, "pd_vs_impedance_contact_torque.png")
    return written


def _currents(plt, r: Result, title: str):
    fig, ax = plt.subplots(figsize=(6.4, 4))
    ax.plot(r["time_s"], r["current_ff_a"], label="feed-forward i_ff")
    ax.plot(r["time_s"], r["current_fb_a"], label="feedback i_fb")
    ax.plot(r["time_s"], r["current_a"], "k", lw=0.8, label="applied i (saturated)")
    ax.set(xlabel="time [s]", ylabel="current [A]", title=title)
    ax.legend()
    ax.grid(alpha=0.3)
    return fig
