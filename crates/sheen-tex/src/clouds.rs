//! Point clouds opened for `texture3d` and point-based lookups, one load
//! per file and frame shared by every thread, as textures are
//! ([`TextureCache::point_cloud`]).

use crate::nearest::{KdTree, Lookup3d};
use crate::pointbased::Octree;
use crate::points::PointCloud;
use crate::{TexError, TextureCache};
use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, OnceLock};

pub(crate) type CloudTable = Mutex<HashMap<String, Arc<OnceLock<Arc<OpenedCloud>>>>>;

/// A cloud read into memory with its search structures: the k-d tree at
/// once, the octree of aggregate discs when first asked for.
pub struct LoadedCloud {
    pub cloud: PointCloud,
    tree: KdTree,
    octree: OnceLock<Octree>,
}

impl LoadedCloud {
    pub fn new(cloud: PointCloud) -> LoadedCloud {
        let tree = KdTree::new(&cloud.positions);
        LoadedCloud { cloud, tree, octree: OnceLock::new() }
    }

    pub fn lookup(&self) -> Lookup3d<'_> {
        Lookup3d { cloud: &self.cloud, tree: &self.tree }
    }

    pub fn octree(&self) -> &Octree {
        self.octree.get_or_init(|| Octree::new(&self.cloud))
    }
}

/// The outcome of opening a point cloud, with its error told once.
pub struct OpenedCloud {
    pub name: String,
    pub result: Result<LoadedCloud, TexError>,
    reported: AtomicBool,
}

impl OpenedCloud {
    /// The error, the first time it is asked for.
    pub fn take_error(&self) -> Option<&TexError> {
        match &self.result {
            Err(e) if !self.reported.swap(true, Ordering::Relaxed) => Some(e),
            _ => None,
        }
    }
}

impl TextureCache {
    /// The point cloud called `name` (found along the texture search
    /// path), read the first time it is asked for.
    pub fn point_cloud(&self, name: &str) -> Arc<OpenedCloud> {
        let cell = {
            let mut map = self.clouds.lock().unwrap_or_else(|e| e.into_inner());
            map.entry(name.to_string()).or_default().clone()
        };
        cell.get_or_init(|| {
            let result = if name.is_empty() {
                Err(TexError::new("the name is empty"))
            } else {
                self.resolve(name).and_then(|path| PointCloud::read(&path)).map(LoadedCloud::new)
            };
            Arc::new(OpenedCloud { name: name.into(), result, reported: AtomicBool::new(false) })
        })
        .clone()
    }
}
