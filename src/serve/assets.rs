//! The pages of `heft serve` (the designer; the study's headset page and
//! console) and their assets, embedded in the binary: the pages work with
//! no network. three.js 0.170.0 (MIT, its licence beside
//! it) is vendored in `web/vendor/three-0.170.0` as published on npm.

/// An embedded file.
#[derive(Debug, Clone, Copy)]
pub struct Asset {
    /// Its path on the server.
    pub path: &'static str,
    /// Its MIME type.
    pub content_type: &'static str,
    /// Its bytes.
    pub bytes: &'static [u8],
}

const HTML: &str = "text/html; charset=utf-8";
const JS: &str = "text/javascript; charset=utf-8";

/// Every embedded file.
pub const ASSETS: &[Asset] = &[
    Asset {
        path: "/",
        content_type: HTML,
        bytes: include_bytes!("../../web/index.html"),
    },
    Asset {
        path: "/index.html",
        content_type: HTML,
        bytes: include_bytes!("../../web/index.html"),
    },
    Asset {
        path: "/app.js",
        content_type: JS,
        bytes: include_bytes!("../../web/app.js"),
    },
    Asset {
        path: "/style.css",
        content_type: "text/css; charset=utf-8",
        bytes: include_bytes!("../../web/style.css"),
    },
    Asset {
        path: "/study",
        content_type: HTML,
        bytes: include_bytes!("../../web/study/index.html"),
    },
    Asset {
        path: "/study/study.js",
        content_type: JS,
        bytes: include_bytes!("../../web/study/study.js"),
    },
    Asset {
        path: "/study/console",
        content_type: HTML,
        bytes: include_bytes!("../../web/study/console.html"),
    },
    Asset {
        path: "/study/console.js",
        content_type: JS,
        bytes: include_bytes!("../../web/study/console.js"),
    },
    Asset {
        path: "/vendor/three-0.170.0/three.module.min.js",
        content_type: JS,
        bytes: include_bytes!("../../web/vendor/three-0.170.0/three.module.min.js"),
    },
    Asset {
        path: "/vendor/three-0.170.0/OrbitControls.js",
        content_type: JS,
        bytes: include_bytes!("../../web/vendor/three-0.170.0/OrbitControls.js"),
    },
    Asset {
        path: "/vendor/three-0.170.0/LICENSE",
        content_type: "text/plain; charset=utf-8",
        bytes: include_bytes!("../../web/vendor/three-0.170.0/LICENSE"),
    },
];

/// The asset at `path`.
pub fn find(path: &str) -> Option<&'static Asset> {
    ASSETS.iter().find(|a| a.path == path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_page_names_only_embedded_assets() {
        let page = std::str::from_utf8(find("/").unwrap().bytes).unwrap();
        for needle in [
            "/style.css",
            "/app.js",
            "/vendor/three-0.170.0/three.module.min.js",
        ] {
            assert!(page.contains(needle), "{needle}");
            assert!(find(needle).is_some(), "{needle} is not embedded");
        }
        assert!(
            !page.contains("http://") && !page.contains("https://"),
            "the page loads nothing from the network"
        );
    }

    #[test]
    fn the_study_pages_name_only_embedded_assets() {
        for (page, needles) in [
            (
                "/study",
                &[
                    "/study/study.js",
                    "/vendor/three-0.170.0/three.module.min.js",
                ][..],
            ),
            ("/study/console", &["/study/console.js"][..]),
        ] {
            let text = std::str::from_utf8(find(page).unwrap().bytes).unwrap();
            for needle in needles {
                assert!(text.contains(needle), "{page}: {needle}");
                assert!(find(needle).is_some(), "{needle} is not embedded");
            }
            assert!(!text.contains("http://") && !text.contains("https://"));
        }
    }
}
