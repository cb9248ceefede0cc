//! Chapter 8 inputs: the library's built-in thesis constants (the CLI defaults) equal the
//! shipped tables as printed.

use mrlab_core::table::CsvTable;
use mrlab_vehicle::fuzzy::term_index;
use mrlab_vehicle::quarter::QuarterCar;
use mrlab_vehicle::thesis;

use crate::root;

fn table(name: &str) -> CsvTable {
    CsvTable::read(&root().join("datasets/thesis").join(name)).expect("shipped table")
}

#[test]
fn built_in_constants_equal_the_shipped_tables() {
    let t = table("table_8_1_force_polynomial.csv");
    assert_eq!(t.num("shear_mode").unwrap(), thesis::SHEAR_8_1.to_vec());
    assert_eq!(t.num("mixed_mode").unwrap(), thesis::MIXED_8_1.to_vec());
    let t = table("table_7_6_flux_yield.csv");
    let tab: Vec<(f64, f64)> = t.num("current_a").unwrap().into_iter().zip(t.num("yield_stress_pa").unwrap()).collect();
    assert_eq!(tab, thesis::YIELD_7_6.to_vec());
    let t = table("table_8_4_pid.csv");
    assert_eq!((t.num("Kp").unwrap()[0], t.num("Ki").unwrap()[0], t.num("Kd").unwrap()[0]), thesis::PID_8_4);
    let t = table("table_8_3_fuzzy_rules.csv");
    for (i, r) in t.rows.iter().enumerate() {
        for j in 0..5 {
            assert_eq!(term_index(&r[j + 1]), Some(thesis::RULES_8_3[i][j]), "rule {i},{j}");
        }
    }
    let t = table("table_8_5_quarter_car.csv");
    let v = t.num("value").unwrap();
    let q = QuarterCar::TABLE_8_5;
    assert_eq!(v, vec![q.m_s_kg, q.m_u_kg, q.k_s_n_m, q.k_t_n_m, q.c_s_n_s_m, q.c_t_n_s_m]);
    let t = table("table_8_6_three_wheeler.csv");
    let v = t.num("value").unwrap();
    let w = mrlab_vehicle::three_wheeler::ThreeWheeler::table_8_6();
    let expect = [
        w.m_s_kg,
        w.m_u_kg[0],
        w.m_u_kg[1],
        w.m_u_kg[2],
        w.i_roll_kg_m2,
        w.i_pitch_kg_m2,
        w.k_s_n_m[0],
        w.k_s_n_m[1],
        w.k_s_n_m[2],
        w.k_t_n_m[0],
        w.k_t_n_m[1],
        w.k_t_n_m[2],
        w.c_t_n_s_m[0],
        w.c_t_n_s_m[1],
        w.c_t_n_s_m[2],
        w.l_lat_m[0],
        w.l_lat_m[1],
        w.l_long_m[0],
        w.l_long_m[1],
    ];
    assert_eq!(v, expect.to_vec());
}
