use mrlab_doe::model::{Term, model_matrix, parse_terms};
use mrlab_doe::regress::{FittedModel, fit};

use super::Global;
use crate::cli::RegressArgs;
use crate::output::{BadInput, Failure, print_json};

pub fn run(a: RegressArgs, g: &mut Global) -> Result<(), Failure> {
    let t = mrlab_ingest::read_raw_table(&a.input).map_err(Failure::bad_input)?;
    // variables: every numeric column other than the response, by header name
    let vars: Vec<String> = t.names.iter().filter(|n| **n != a.response).cloned().collect();
    let mut terms = parse_terms(&a.terms, &vars).map_err(Failure::bad_input)?;
    let used: Vec<usize> = (0..vars.len())
        .filter(|i| terms.iter().any(|t| matches!(t, Term::Monomial(f) if f.iter().any(|x| x.0 == *i))))
        .collect();
    let cols: Vec<Vec<f64>> = vars
        .iter()
        .enumerate()
        .map(|(i, n)| if used.contains(&i) { t.column(&a.input, n) } else { Ok(vec![0.0; t.cells.len()]) })
        .collect::<Result<_, _>>()
        .map_err(Failure::bad_input)?;
    let rows: Vec<Vec<f64>> = (0..t.cells.len()).map(|r| cols.iter().map(|c| c[r]).collect()).collect();
    if !a.no_intercept {
        terms.insert(0, Term::Intercept);
    }
    let y_raw = t.column(&a.input, &a.response).map_err(Failure::bad_input)?;
    let transform = a.transform;
    let y = transform.apply(&y_raw).map_err(Failure::bad_input)?;
    let (x, ranges) = model_matrix(&terms, &rows, None, &vars).map_err(Failure::bad_input)?;
    let cn = mrlab_doe::model::column_names(&terms, &ranges, &vars);
    let f = fit(&x, &y, &terms, &ranges, &cn, 0.95).map_err(Failure::bad_input)?;
    if g.json {
        let model = FittedModel::from_fit(&a.response, &vars, &vec![(0.0, 1.0); vars.len()], &f, transform);
        print_json(
            &serde_json::json!({"response": a.response, "transform": transform, "coefficients": f.coefficients, "r2": f.r2, "adj_r2": f.adj_r2, "pred_r2": f.pred_r2(), "std_dev": f.std_dev(), "df_resid": f.df_resid, "cases": f.cases, "model": model}),
        )?;
        return Ok(());
    }
    if y_raw.len() != rows.len() {
        return Err(Failure::bad_input(BadInput("response and predictors differ in length".into())));
    }
    println!("{} ~ {} ({} runs, transform {})", a.response, cn.join(" + "), f.n, transform.name());
    println!("{:<24} {:>16} {:>14} {:>9} {:>10} {:>8}", "term", "estimate", "std error", "t", "p", "VIF");
    for c in &f.coefficients {
        println!(
            "{:<24} {:>16.8} {:>14.6} {:>9.3} {:>10.4} {:>8}",
            c.name,
            c.estimate,
            c.std_error,
            c.t,
            c.p,
            crate::output::cell(c.vif, 3)
        );
    }
    println!(
        "R² {:.6}  adj R² {:.6}  pred R² {:.6}  residual sd {:.6}  df {}",
        f.r2,
        f.adj_r2,
        f.pred_r2(),
        f.std_dev(),
        f.df_resid
    );
    Ok(())
}
