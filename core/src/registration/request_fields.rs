//! The checks of a registration request's fields that every transport applies alike: the choice
//! of support plane.

use super::request::TableChoice;
use crate::error::{Error, Result};
use crate::geometry::Plane;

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
    use crate::math::Vector;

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
