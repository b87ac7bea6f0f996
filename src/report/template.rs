//! The minijinja environment: templates embedded in the binary, strict about undefined
//! values, HTML auto-escaping on for `.html` templates.

use std::collections::BTreeMap;

use minijinja::{Environment, UndefinedBehavior, Value};
use serde::Serialize;

use super::error::ReportError;
use super::figures::FigureSet;
use super::model::ReportModel;
use super::view::ReportView;

const TEMPLATES: [(&str, &str); 10] = [
    ("index.html", include_str!("templates/index.html")),
    ("first_screen.html", include_str!("templates/first_screen.html")),
    ("eq8_readings.html", include_str!("templates/eq8_readings.html")),
    ("links.html", include_str!("templates/links.html")),
    ("sweeps.html", include_str!("templates/sweeps.html")),
    ("flipped.html", include_str!("templates/flipped.html")),
    ("table.html", include_str!("templates/table.html")),
    ("cell.html", include_str!("templates/cell.html")),
    ("figure.html", include_str!("templates/figure.html")),
    // The stylesheet the ensemble and diff pages inline too.
    ("report.css", crate::html::REPORT_CSS),
];

fn template_error(template: &str, error: minijinja::Error) -> ReportError {
    let mut message = error.to_string();
    if let Some(line) = error.line() {
        message = format!("line {line}: {message}");
    }
    ReportError::Template { template: template.to_string(), message }
}

fn environment() -> Result<Environment<'static>, ReportError> {
    let mut env = Environment::new();
    env.set_undefined_behavior(UndefinedBehavior::Strict);
    // Escape by file name: .html is escaped, the stylesheet is not (it holds no input text).
    env.set_auto_escape_callback(|name| if name.ends_with(".html") { minijinja::AutoEscape::Html } else { minijinja::AutoEscape::None });
    for (name, source) in TEMPLATES {
        env.add_template(name, source).map_err(|e| template_error(name, e))?;
    }
    Ok(env)
}

/// A serde value as a template value, via JSON (numbers, strings, lists, maps, null).
fn to_value(value: &impl Serialize, what: &str) -> Result<Value, ReportError> {
    let json = serde_json::to_value(value)
        .map_err(|e| ReportError::Template { template: "index.html".to_string(), message: format!("cannot serialize the {what}: {e}") })?;
    Ok(from_json(json))
}

fn from_json(json: serde_json::Value) -> Value {
    match json {
        serde_json::Value::Null => Value::from(()),
        serde_json::Value::Bool(b) => Value::from(b),
        serde_json::Value::Number(n) => match (n.as_u64(), n.as_i64(), n.as_f64()) {
            (Some(u), _, _) => Value::from(u),
            (_, Some(i), _) => Value::from(i),
            (_, _, Some(f)) => Value::from(f),
            _ => Value::from(()),
        },
        serde_json::Value::String(s) => Value::from(s),
        serde_json::Value::Array(items) => Value::from(items.into_iter().map(from_json).collect::<Vec<Value>>()),
        serde_json::Value::Object(map) => Value::from(map.into_iter().map(|(k, v)| (k, from_json(v))).collect::<BTreeMap<String, Value>>()),
    }
}

/// The sections a report has only with the node behind them.
pub struct Sections {
    pub eq8: Option<super::eq8_readings::Eq8View>,
    pub links: Option<super::links::LinksView>,
}

/// What the index template reads but the figures, as template values.
pub struct Context(BTreeMap<&'static str, Value>);

impl Context {
    pub fn of(
        model: &ReportModel,
        view: &ReportView,
        first_screen: &super::first_screen::FirstScreenView,
        evidence: &super::evidence::EvidenceView,
        sweeps: Option<&super::sweeps::SweepsView>,
        sections: &Sections,
    ) -> Result<Context, ReportError> {
        let mut context = BTreeMap::new();
        context.insert("model", to_value(model, "report model")?);
        context.insert("view", to_value(view, "report view")?);
        context.insert("first_screen", to_value(first_screen, "first screen")?);
        context.insert("evidence", to_value(evidence, "evidence")?);
        context.insert("sweeps", to_value(&sweeps, "sweeps")?);
        context.insert("eq8", to_value(&sections.eq8, "eq. (8) readings")?);
        context.insert("links", to_value(&sections.links, "robot-to-robot links")?);
        Ok(Context(context))
    }
}

pub fn render_index(Context(mut context): Context, figures: &FigureSet) -> Result<String, ReportError> {
    let env = environment()?;
    context.insert("figures", to_value(figures, "figures")?);
    let template = env.get_template("index.html").map_err(|e| template_error("index.html", e))?;
    template.render(Value::from(context)).map_err(|e| template_error("index.html", e))
}
