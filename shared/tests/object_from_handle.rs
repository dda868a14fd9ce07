//! Motion capture gives the handle's position; the object's configuration comes from it
//! (`ObjectConfig::configuration_from_handle`). For every object of the catalogue, over its
//! whole range, the handle's position at q gives q back.

use pathwise_shared::config::{object_catalogue, ObjectKind};

#[test]
fn every_catalogue_object_gives_its_configuration_back_from_its_handle() {
    for o in object_catalogue(None).unwrap() {
        for i in 0..=20 {
            let q = o.limits[0] + (o.limits[1] - o.limits[0]) * i as f64 / 20.0;
            let back = o.configuration_from_handle(o.handle_at(q));
            assert!((back - q).abs() < 1e-9, "{}: q {q}, back {back}", o.name);
        }
        // and the handle really moves along the joint: a hinge keeps its radius, a slide
        // moves by q
        let (h0, h1) = (o.handle_at(o.limits[0]), o.handle_at(o.limits[1]));
        let d = (0..3).map(|k| (h1[k] - h0[k]).powi(2)).sum::<f64>().sqrt();
        match o.kind {
            ObjectKind::Prismatic => assert!((d - (o.limits[1] - o.limits[0])).abs() < 1e-9),
            ObjectKind::Revolute => assert!(d > 0.1, "{}: {d}", o.name),
        }
    }
}
