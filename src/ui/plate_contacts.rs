//! The force plates' contacts, one row each (plate, start–end time, the foot found
//! automatically) with the user's choice: Auto, Left, Right or Invalid (not a measured stance).
//! The choice is saved in the trial's session (`plates`) and the analysis runs again with it
//! ([`crate::dynamics::analysis::AnalysisOptions::plate_choices`]). A trial whose model cannot be
//! built still lists its contacts (no foot is found without a model: the user gives it), and the
//! contacts with a foot can be taken as the hand labels (a heel strike where the plate is
//! loaded, a toe off where it is unloaded).

use eframe::egui;

use super::detectors::UseMode;
use super::facts::PlateContact;
use super::labelling;
use super::state::Shared;
use crate::events::Events;
use crate::session::{Foot, PlateChoice};

/// The contacts with a foot as events: a heel strike at each contact's start, a toe off at its
/// end (none for a contact that lasts to the end of the recording); invalid contacts and
/// contacts of no known foot give none.
pub fn events_of(contacts: &[PlateContact]) -> Events {
    let mut out = Events::default();
    for c in contacts {
        let f = match c.side {
            Some(Foot::Left) => &mut out.left,
            Some(Foot::Right) => &mut out.right,
            None => continue,
        };
        f.heel_strike.push(c.on_s);
        if let Some(off) = c.off_s {
            f.toe_off.push(off);
        }
    }
    for f in [&mut out.left, &mut out.right] {
        f.heel_strike.sort_by(f64::total_cmp);
        f.toe_off.sort_by(f64::total_cmp);
    }
    out
}

fn foot_name(f: Option<Foot>) -> &'static str {
    f.map_or("no foot found", Foot::name)
}

/// The contacts' list with a choice each, and "use these contacts as labels" (`mode`: how).
pub fn ui(ui: &mut egui::Ui, s: &mut Shared, mode: UseMode) {
    let Some(l) = &s.loaded else { return };
    let contacts = &l.facts.plate_contacts;
    if contacts.is_empty() {
        return;
    }
    ui.strong("Plate contacts").on_hover_text(
        "each contact's foot: Auto (found from the feet's positions over the plate), Left, Right, \
         or Invalid (not a measured stance: two feet on the plate, a foot half off it); saved in \
         the session, the analysis runs again",
    );
    let mut chosen: Option<(usize, Option<PlateChoice>)> = None;
    egui::Grid::new("plate_contacts")
        .num_columns(3)
        .spacing([8.0, 2.0])
        .show(ui, |ui| {
            for (i, c) in contacts.iter().enumerate() {
                let span = match c.off_s {
                    Some(off) => format!("{:.3}–{:.3} s", c.on_s, off),
                    None => format!("from {:.3} s", c.on_s),
                };
                ui.monospace(format!("{} {span}", c.plate));
                ui.label(format!("auto: {}", foot_name(c.auto_side)));
                let current = c.choice;
                let text = current.map_or("Auto", |c| match c {
                    PlateChoice::Left => "Left",
                    PlateChoice::Right => "Right",
                    PlateChoice::Invalid => "Invalid",
                });
                let name = format!("foot of the contact on {} at {:.3} s", c.plate, c.on_s);
                let mut pick = current;
                egui::ComboBox::from_id_salt(("plate_choice", i))
                    .selected_text(text)
                    .show_ui(ui, |ui| {
                        ui.selectable_value(&mut pick, None, "Auto");
                        ui.selectable_value(&mut pick, Some(PlateChoice::Left), "Left");
                        ui.selectable_value(&mut pick, Some(PlateChoice::Right), "Right");
                        ui.selectable_value(&mut pick, Some(PlateChoice::Invalid), "Invalid");
                    })
                    .response
                    .on_hover_text(&name)
                    .widget_info(|| egui::WidgetInfo::labeled(egui::Role::ComboBox, true, &name));
                if pick != current {
                    chosen = Some((i, pick));
                }
                ui.end_row();
            }
        });
    let events = events_of(contacts);
    let n = events.count();
    let unknown = contacts
        .iter()
        .filter(|c| c.side.is_none() && c.choice != Some(PlateChoice::Invalid))
        .count();
    if unknown > 0 {
        ui.label(
            egui::RichText::new(format!(
                "{} with no foot: choose Left or Right to use {}",
                super::count(unknown, "contact", None),
                if unknown == 1 { "it" } else { "them" }
            ))
            .small()
            .weak(),
        );
    }
    let used = ui
        .add_enabled(
            n > 0,
            egui::Button::new(format!("Use these contacts as labels ({n})")),
        )
        .on_hover_text(
            "a heel strike where each contact with a foot starts, a toe off where it ends (invalid \
             contacts give none); as chosen under \"use as labels\"",
        )
        .clicked();
    if let Some((i, choice)) = chosen {
        labelling::set_plate_choice(s, i, choice);
    } else if used {
        labelling::use_as_labels(s, "the plates' contacts", &events, mode);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::session::PlateAssignment;

    /// Without a model (a refused trial) the contacts have no foot found, so they give no
    /// labels; the user's Left / Right give them theirs, Invalid takes one out.
    #[test]
    fn contacts_without_a_model_become_labels_once_given_a_foot() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/walking2.c3d");
        let trial = crate::io::open(&path, &crate::io::OpenOptions::default()).unwrap();
        let mut contacts = super::super::facts::TrialFacts::of(&trial, Some(&path)).plate_contacts;
        assert_eq!(contacts.len(), 2, "{contacts:?}");
        assert!(contacts.iter().all(|c| c.side.is_none()));
        assert!(events_of(&contacts).is_empty());
        let choice = |c: &PlateContact, foot| PlateAssignment {
            series: c.plate.clone(),
            start_s: c.on_s,
            end_s: c.last_s,
            foot,
        };
        let fp2 = contacts.iter().find(|c| c.plate == "fp2").unwrap().clone();
        let fp1 = contacts.iter().find(|c| c.plate == "fp1").unwrap().clone();
        let mut choices = vec![
            choice(&fp2, PlateChoice::Left),
            choice(&fp1, PlateChoice::Right),
        ];
        for c in &mut contacts {
            c.choose(&choices);
        }
        let e = events_of(&contacts);
        assert_eq!(e.left.heel_strike, vec![fp2.on_s]);
        assert_eq!(e.left.toe_off, vec![fp2.off_s.unwrap()]);
        assert_eq!(e.right.heel_strike, vec![fp1.on_s]);
        choices[1].foot = PlateChoice::Invalid;
        for c in &mut contacts {
            c.choose(&choices);
        }
        let e = events_of(&contacts);
        assert!(e.right.heel_strike.is_empty() && e.right.toe_off.is_empty());
        assert_eq!(e.left.heel_strike.len(), 1);
    }
}
