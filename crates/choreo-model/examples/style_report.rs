//! Leave-one-dance-out accuracy of the style classifier over every real dance of a data set
//! (issue 24): each dance's 4 s windows classified by a classifier trained on all the others.
//!
//! ```sh
//! choreo dataset import dance-with-melody $CHOREO_DATA/dance-with-melody /tmp/dwm
//! cargo run --release -p choreo-model --example style_report -- /tmp/dwm
//! ```

use choreo_model::style::{style_leave_one_out, styled_dances};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let Some(data) = std::env::args().nth(1) else {
        return Err("usage: style_report DATA_SET_DIR (an imported data set)".into());
    };
    let dances = styled_dances(&data, None)?;
    let report = style_leave_one_out(&dances)?;
    println!("leave-one-dance-out over {} dances:", dances.len());
    for (dance, (style, classes)) in dances.iter().zip(&report.motions) {
        let right = classes.iter().filter(|&&c| c == Some(*style)).count();
        println!(
            "  {:<12} {:<8} {:>4} windows, {:>5.1} % recognised as {}",
            dance.name,
            format!("{:?}", dance.split).to_lowercase(),
            classes.len(),
            100.0 * right as f64 / classes.len().max(1) as f64,
            report.styles[*style]
        );
    }
    println!(
        "accuracy over all windows: {:.1} %",
        100.0 * report.accuracy()
    );
    println!("confusion (rows: true style, columns: recognised, % of the row's windows):");
    let mut header = format!("  {:<8}", "");
    for style in report.styles.iter().map(String::as_str).chain(["still"]) {
        header.push_str(&format!(" {style:>8}"));
    }
    println!("{header}");
    for (style, row) in report.styles.iter().zip(report.confusion()) {
        let mut line = format!("  {style:<8}");
        for share in row {
            line.push_str(&format!(" {:>8.1}", 100.0 * share));
        }
        println!("{line}");
    }
    Ok(())
}
