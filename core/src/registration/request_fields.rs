//! The checks of a registration request's fields that every transport applies alike: an inline
//! model's points and normals, and the choice of support plane.

use super::request::{ModelSource, TableChoice};
use crate::error::{Error, Result};
use crate::geometry::Plane;
use crate::math::{Point, Vector};

impl ModelSource {
    /// An inline model: finite points and, when given, one finite normal per point (the size
    /// limit is [`super::RegistrationModel::inline`]'s).
    pub fn inline_cloud(points: Vec<Point>, normals: Option<Vec<Vector>>) -> Result<Self> {
        if let Some(n) = &normals
            && n.len() != points.len()
        {
            return Err(Error::invalid(
                "model_cloud.normals",
                format!(
                    "needs one normal per point ({} points), got {}",
                    points.len(),
                    n.len()
                ),
            ));
        }
        all_finite("model_cloud.points", points.iter().map(|p| &p.coords))?;
        all_finite("model_cloud.normals", normals.iter().flatten())?;
        Ok(ModelSource::Cloud { points, normals })
    }
}

fn all_finite<'a>(field: &str, vectors: impl IntoIterator<Item = &'a Vector>) -> Result<()> {
    match vectors
        .into_iter()
        .find(|v| !v.iter().all(|c| c.is_finite()))
    {
        Some(v) => Err(Error::invalid(
            field,
            format!("must be finite, got [{}, {}, {}]", v.x, v.y, v.z),
        )),
        None => Ok(()),
    }
}

impl TableChoice {
    /// The support plane a request asks for: the given plane, none (`no_table`: the scene is the
    /// object alone), or one estimated from the scene; a plane together with `no_table` is
    /// refused.
    pub fn from_request(table: Option<Plane>, no_table: bool) -> Result<Self> {
        match (table, no_table) {
            (Some(_), true) => Err(Error::invalid("table", "cannot be given with no_table")),
            (Some(plane), false) => Ok(TableChoice::Given(plane)),
            (None, true) => Ok(TableChoice::None),
            (None, false) => Ok(TableChoice::Estimate),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::ErrorKind;

    #[test]
    fn an_inline_model_needs_finite_points_and_one_normal_each() {
        let points = vec![Point::origin(), Point::new(0.1, 0.0, 0.0)];
        let ok = ModelSource::inline_cloud(points.clone(), Some(vec![Vector::x(); 2])).unwrap();
        assert!(matches!(ok, ModelSource::Cloud { .. }));
        let e = ModelSource::inline_cloud(points.clone(), Some(vec![Vector::x()])).unwrap_err();
        assert!(e.to_string().contains("model_cloud.normals"), "{e}");
        let mut bad = points;
        bad[1].x = f64::NAN;
        let e = ModelSource::inline_cloud(bad, None).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::InvalidArgument);
        assert!(e.to_string().contains("model_cloud.points"), "{e}");
    }

    #[test]
    fn a_given_table_excludes_no_table() {
        let plane = Plane::new(Vector::z(), 0.0).unwrap();
        assert!(TableChoice::from_request(Some(plane), true).is_err());
        assert_eq!(
            TableChoice::from_request(Some(plane), false).unwrap(),
            TableChoice::Given(plane)
        );
        assert_eq!(
            TableChoice::from_request(None, true).unwrap(),
            TableChoice::None
        );
        assert_eq!(
            TableChoice::from_request(None, false).unwrap(),
            TableChoice::Estimate
        );
    }
}
