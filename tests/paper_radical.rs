//! The paper's Radical city bicycle (`models/radical.mbd`) against a separate derivation
//! (`tests/paper_support`): its equilibrium, `M`, `K`, `C`, `B_u`, `B_ud` and modes; its static
//! wheel loads, spring, hand-arm and saddle deflections by free-body diagrams; its motion ratios;
//! the wheel rate its stiffness matrix holds (the physical `k i²`); and the paper's Tables 3 and 4
//! and section 3.4.1 estimates beside mbody's, printed for docs/paper_bicycles.md (`cargo test
//! --test paper_radical -- --nocapture`).

mod paper_support;
mod zoo_support;

use mbody::core::Model;
use paper_support::checks::{
    against_the_hand_derivation, estimates_follow_k_i, hops_follow_the_physical_rate, print_tables,
    solved, statics, wheel_rates_are_k_i_squared,
};
use paper_support::paper::RADICAL;
use paper_support::{Arm, Bike, Support};

mbody::model!("models/radical.mbd");

/// The bicycle as the hand derivation reads it from the parameters.
fn bike(p: &RadicalParams) -> Bike {
    Bike {
        g: p.g,
        m_r: p.m_r,
        i_r: p.I_r,
        rider_cg: [p.x_rg, p.z_rg],
        shoulder: [p.x_rsh, p.z_rsh],
        m_cf: p.m_cf,
        i_cf: p.I_cf,
        seat: [p.x_cs, p.z_cs],
        k_seat: p.k_seat,
        c_seat: p.c_seat,
        support: Support::Arms {
            k: p.k_arm,
            c: p.c_arm,
            free_length: p.L_arm,
            handlebar: [p.x_ch, p.z_ch],
        },
        front: Arm {
            m: p.m_fs,
            i: p.I_fs,
            cg: [p.x_fg_s, p.z_fg_s],
            hub: [p.x_fh, p.z_fh],
            mount: [p.x_fm, p.z_fm],
            pivot_on_frame: [p.x_cfp, p.z_cfp],
            mount_on_frame: [p.x_cfm, p.z_cfm],
            k_spring: p.k_fsp,
            c_damper: p.c_fd,
            r_w: p.r_fw,
            i_w: p.I_fw,
            k_t: p.k_ft,
            c_t: p.c_ft,
        },
        rear: Arm {
            m: p.m_rs,
            i: p.I_rs,
            cg: [p.x_rg_s, p.z_rg_s],
            hub: [p.x_rh, p.z_rh],
            mount: [p.x_rm, p.z_rm],
            pivot_on_frame: [p.x_crp, p.z_crp],
            mount_on_frame: [p.x_crm, p.z_crm],
            k_spring: p.k_rsp,
            c_damper: p.c_rd,
            r_w: p.r_rw,
            i_w: p.I_rw,
            k_t: p.k_rt,
            c_t: p.c_rt,
        },
    }
}

#[test]
fn structure() {
    let info = Radical.info();
    assert_eq!(info.dof(), 7);
    assert_eq!(info.contacts, ["front_tire", "rear_tire"]);
    let inputs: Vec<&str> = info.inputs.iter().map(|i| i.name.as_str()).collect();
    assert_eq!(inputs, ["u_F", "u_B"], "the front road input first");
    for name in ["frame.seat", "frame.handlebar"] {
        assert!(info.point_index(name).is_some(), "{name}");
    }
}

#[test]
fn equilibrium_matrices_and_modes_against_the_hand_derivation() {
    let p = RadicalParams::default();
    against_the_hand_derivation(&Radical, &p, &bike(&p));
}

#[test]
fn static_loads_and_deflections_by_free_body_diagrams() {
    let p = RadicalParams::default();
    let b = bike(&p);
    let (eq, _, _) = against_the_hand_derivation(&Radical, &p, &b);
    let st = statics(&Radical, &p, &b, &eq.q);
    // The hands push on the handlebars (the arm spring is compressed), the saddle is compressed.
    assert!(st.support_deflection < 0.0 && st.z_r < 0.0);
}

#[test]
fn motion_ratios_and_the_physical_wheel_rate() {
    let p = RadicalParams::default();
    wheel_rates_are_k_i_squared(&Radical, &p, &bike(&p));
}

#[test]
fn the_papers_estimates_follow_from_its_table_3_with_k_i() {
    estimates_follow_k_i(&bike(&RadicalParams::default()), &RADICAL.wheels, false);
}

#[test]
fn the_swingarm_hops_follow_k_i_squared() {
    let p = RadicalParams::default();
    let b = bike(&p);
    let (modes, st, ratios) = solved(&Radical, &p, &b);
    hops_follow_the_physical_rate(&modes, &b, &st, ratios);
}

#[test]
fn tables() {
    let p = RadicalParams::default();
    let b = bike(&p);
    let (modes, st, ratios) = solved(&Radical, &p, &b);
    print_tables(
        "Radical",
        &b,
        &st,
        ratios,
        &modes,
        &RADICAL.wheels,
        &RADICAL.modes,
    );
}
