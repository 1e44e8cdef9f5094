# sed -E script: old spec references -> docs/. Generated with docs/REFERENCE-MAP.md.
# Apply: sed -E -i -f docs/reference-map.sed FILE...  (order matters: longer keys first)
s/\.\.\/shared\/spec\/MODEL\.md/docs\/model.md/g
s/\.\.\/shared\/spec\/VALIDATION\.md/docs\/validation.md/g
s/\.\.\/seed\//the studied paper (see docs\/model.md#sources-and-confidence-tags)/g
s/MODEL(\.md)? §13\.10([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#modelling-choices-and-limits/g
s/MODEL(\.md)? §13\.11([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#modelling-choices-and-limits/g
s/MODEL(\.md)? §13\.12([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#modelling-choices-and-limits/g
s/MODEL(\.md)? §13\.13([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#modelling-choices-and-limits/g
s/MODEL(\.md)? §13\.14([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#modelling-choices-and-limits/g
s/MODEL(\.md)? §13\.1([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#modelling-choices-and-limits/g
s/MODEL(\.md)? §13\.2([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#modelling-choices-and-limits/g
s/MODEL(\.md)? §13\.3([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#modelling-choices-and-limits/g
s/MODEL(\.md)? §13\.4([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#modelling-choices-and-limits/g
s/MODEL(\.md)? §13\.5([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#modelling-choices-and-limits/g
s/MODEL(\.md)? §13\.6([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#modelling-choices-and-limits/g
s/MODEL(\.md)? §13\.7([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#modelling-choices-and-limits/g
s/MODEL(\.md)? §13\.8([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#modelling-choices-and-limits/g
s/MODEL(\.md)? §13\.9([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#modelling-choices-and-limits/g
s/MODEL(\.md)? §16\.1([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#the-exact-route/g
s/MODEL(\.md)? §16\.2([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#the-exact-route/g
s/MODEL(\.md)? §16\.3([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#the-exact-route/g
s/MODEL(\.md)? §16\.4([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#the-exact-route/g
s/MODEL(\.md)? §2\.1([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#the-drill-string-equations/g
s/MODEL(\.md)? §2\.2([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#the-drill-string-equations/g
s/MODEL(\.md)? §2\.3([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#rigid-body-and-elastic-motion/g
s/MODEL(\.md)? §2\.4([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#rigid-body-and-elastic-motion/g
s/MODEL(\.md)? §3\.1([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#modes-of-the-stepped-string/g
s/MODEL(\.md)? §3\.2([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#modes-of-the-stepped-string/g
s/MODEL(\.md)? §3\.3([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#modes-of-the-stepped-string/g
s/MODEL(\.md)? §3\.4([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#modes-of-the-stepped-string/g
s/MODEL(\.md)? §3\.5([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#modes-of-the-stepped-string/g
s/MODEL(\.md)? §3\.6([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#reduced-equations-of-motion/g
s/MODEL(\.md)? §4\.1([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#bit-rock-law/g
s/MODEL(\.md)? §4\.2([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#depth-of-cut-and-the-state-dependent-delay/g
s/MODEL(\.md)? §4\.3([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#velocity-weakening-friction/g
s/MODEL(\.md)? §4\.4([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#contact-loss-and-stick/g
s/MODEL(\.md)? §6\.1([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#linearisation/g
s/MODEL(\.md)? §6\.2([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#linearisation/g
s/MODEL(\.md)? §6\.3([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#linearisation/g
s/MODEL(\.md)? §6\.4([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#the-trivial-root-of-the-hook-model/g
s/MODEL(\.md)? §6\.5([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#characteristic-equation/g
s/MODEL(\.md)? §7\.1([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#the-modal-route-and-semi-discretization/g
s/MODEL(\.md)? §7\.2([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#the-modal-route-and-semi-discretization/g
s/MODEL(\.md)? §7\.3([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#the-modal-route-and-semi-discretization/g
s/MODEL(\.md)? §7\.4([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#the-modal-route-and-semi-discretization/g
s/MODEL(\.md)? §7\.5([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#the-modal-route-and-semi-discretization/g
s/MODEL(\.md)? §7\.6([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#the-modal-route-and-semi-discretization/g
s/MODEL(\.md)? §7\.7([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#w0_max-and-the-threshold-speed/g
s/MODEL(\.md)? §8\.1([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#model-variants/g
s/MODEL(\.md)? §8\.2([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#model-variants/g
s/MODEL(\.md)? §8\.3([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#model-variants/g
s/MODEL(\.md)? §8\.4([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#model-variants/g
s/MODEL(\.md)? §8\.5([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#top-boundary-conditions/g
s/MODEL(\.md)? §8\.6([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#model-variants/g
s/MODEL(\.md)? §10([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/parameters.md#the-default-set-rec/g
s/MODEL(\.md)? §13([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#modelling-choices-and-limits/g
s/MODEL(\.md)? §14([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#the-modal-route-and-semi-discretization/g
s/MODEL(\.md)? §15([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#why-the-defaults-are-what-they-are/g
s/MODEL(\.md)? §16([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#the-exact-route/g
s/MODEL(\.md)? §0([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#sources-and-confidence-tags/g
s/MODEL(\.md)? §1([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#conventions-and-notation/g
s/MODEL(\.md)? §2([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#the-drill-string-equations/g
s/MODEL(\.md)? §3([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#modes-of-the-stepped-string/g
s/MODEL(\.md)? §4([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#bit-rock-law/g
s/MODEL(\.md)? §5([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#steady-state/g
s/MODEL(\.md)? §6([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#linearisation/g
s/MODEL(\.md)? §7([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#the-modal-route-and-semi-discretization/g
s/MODEL(\.md)? §8([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#model-variants/g
s/MODEL(\.md)? §9([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#top-boundary-conditions/g
s/\(§13\.10([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#modelling-choices-and-limits/g
s/\(§13\.11([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#modelling-choices-and-limits/g
s/\(§13\.12([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#modelling-choices-and-limits/g
s/\(§13\.13([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#modelling-choices-and-limits/g
s/\(§13\.14([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#modelling-choices-and-limits/g
s/\(§13\.1([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#modelling-choices-and-limits/g
s/\(§13\.2([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#modelling-choices-and-limits/g
s/\(§13\.3([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#modelling-choices-and-limits/g
s/\(§13\.4([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#modelling-choices-and-limits/g
s/\(§13\.5([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#modelling-choices-and-limits/g
s/\(§13\.6([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#modelling-choices-and-limits/g
s/\(§13\.7([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#modelling-choices-and-limits/g
s/\(§13\.8([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#modelling-choices-and-limits/g
s/\(§13\.9([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#modelling-choices-and-limits/g
s/\(§16\.1([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#the-exact-route/g
s/\(§16\.2([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#the-exact-route/g
s/\(§16\.3([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#the-exact-route/g
s/\(§16\.4([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#the-exact-route/g
s/\(§2\.1([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#the-drill-string-equations/g
s/\(§2\.2([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#the-drill-string-equations/g
s/\(§2\.3([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#rigid-body-and-elastic-motion/g
s/\(§2\.4([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#rigid-body-and-elastic-motion/g
s/\(§3\.1([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#modes-of-the-stepped-string/g
s/\(§3\.2([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#modes-of-the-stepped-string/g
s/\(§3\.3([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#modes-of-the-stepped-string/g
s/\(§3\.4([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#modes-of-the-stepped-string/g
s/\(§3\.5([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#modes-of-the-stepped-string/g
s/\(§3\.6([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#reduced-equations-of-motion/g
s/\(§4\.1([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#bit-rock-law/g
s/\(§4\.2([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#depth-of-cut-and-the-state-dependent-delay/g
s/\(§4\.3([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#velocity-weakening-friction/g
s/\(§4\.4([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#contact-loss-and-stick/g
s/\(§6\.1([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#linearisation/g
s/\(§6\.2([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#linearisation/g
s/\(§6\.3([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#linearisation/g
s/\(§6\.4([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#the-trivial-root-of-the-hook-model/g
s/\(§6\.5([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#characteristic-equation/g
s/\(§7\.1([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#the-modal-route-and-semi-discretization/g
s/\(§7\.2([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#the-modal-route-and-semi-discretization/g
s/\(§7\.3([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#the-modal-route-and-semi-discretization/g
s/\(§7\.4([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#the-modal-route-and-semi-discretization/g
s/\(§7\.5([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#the-modal-route-and-semi-discretization/g
s/\(§7\.6([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#the-modal-route-and-semi-discretization/g
s/\(§7\.7([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#w0_max-and-the-threshold-speed/g
s/\(§8\.1([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#model-variants/g
s/\(§8\.2([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#model-variants/g
s/\(§8\.3([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#model-variants/g
s/\(§8\.4([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#model-variants/g
s/\(§8\.5([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#top-boundary-conditions/g
s/\(§8\.6([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#model-variants/g
s/\(§10([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/parameters.md#the-default-set-rec/g
s/\(§13([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#modelling-choices-and-limits/g
s/\(§14([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#the-modal-route-and-semi-discretization/g
s/\(§15([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#why-the-defaults-are-what-they-are/g
s/\(§16([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#the-exact-route/g
s/\(§0([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#sources-and-confidence-tags/g
s/\(§1([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#conventions-and-notation/g
s/\(§2([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#the-drill-string-equations/g
s/\(§3([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#modes-of-the-stepped-string/g
s/\(§4([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#bit-rock-law/g
s/\(§5([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#steady-state/g
s/\(§6([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#linearisation/g
s/\(§7([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#the-modal-route-and-semi-discretization/g
s/\(§8([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#model-variants/g
s/\(§9([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/(docs\/model.md#top-boundary-conditions/g
s/VALIDATION(\.md)? V1([–-][VC][0-9])?(, [VC][0-9]([–-][VC][0-9])?)*/docs\/validation.md#v1-hayes-equation/g
s/VALIDATION(\.md)? V2([–-][VC][0-9])?(, [VC][0-9]([–-][VC][0-9])?)*/docs\/validation.md#v2-regenerative-turning-one-degree-of-freedom/g
s/VALIDATION(\.md)? V3([–-][VC][0-9])?(, [VC][0-9]([–-][VC][0-9])?)*/docs\/validation.md#v3-damped-delayed-oscillator/g
s/VALIDATION(\.md)? V4([–-][VC][0-9])?(, [VC][0-9]([–-][VC][0-9])?)*/docs\/validation.md#v4-axial-rigid-body-alone/g
s/VALIDATION(\.md)? V5([–-][VC][0-9])?(, [VC][0-9]([–-][VC][0-9])?)*/docs\/validation.md#v5-modes/g
s/VALIDATION(\.md)? V6([–-][VC][0-9])?(, [VC][0-9]([–-][VC][0-9])?)*/docs\/validation.md#v6-the-state-dependent-delay-linearisation-against-a-nonlinear-simulation/g
s/VALIDATION(\.md)? V7([–-][VC][0-9])?(, [VC][0-9]([–-][VC][0-9])?)*/docs\/validation.md#v7-one-uniform-section-exact-receptances/g
s/VALIDATION(\.md)? V8([–-][VC][0-9])?(, [VC][0-9]([–-][VC][0-9])?)*/docs\/validation.md#v8-static-flexibility-of-the-default-string-at-the-bit/g
s/VALIDATION(\.md)? C1([–-][VC][0-9])?(, [VC][0-9]([–-][VC][0-9])?)*/docs\/validation.md#the-papers-claims-c1-to-c6/g
s/VALIDATION(\.md)? C2([–-][VC][0-9])?(, [VC][0-9]([–-][VC][0-9])?)*/docs\/validation.md#the-papers-claims-c1-to-c6/g
s/VALIDATION(\.md)? C3([–-][VC][0-9])?(, [VC][0-9]([–-][VC][0-9])?)*/docs\/validation.md#the-papers-claims-c1-to-c6/g
s/VALIDATION(\.md)? C4([–-][VC][0-9])?(, [VC][0-9]([–-][VC][0-9])?)*/docs\/validation.md#the-papers-claims-c1-to-c6/g
s/VALIDATION(\.md)? C5([–-][VC][0-9])?(, [VC][0-9]([–-][VC][0-9])?)*/docs\/validation.md#the-papers-claims-c1-to-c6/g
s/VALIDATION(\.md)? C6([–-][VC][0-9])?(, [VC][0-9]([–-][VC][0-9])?)*/docs\/validation.md#the-papers-claims-c1-to-c6/g
s/§13\.10([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#modelling-choices-and-limits/g
s/§13\.11([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#modelling-choices-and-limits/g
s/§13\.12([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#modelling-choices-and-limits/g
s/§13\.13([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#modelling-choices-and-limits/g
s/§13\.14([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#modelling-choices-and-limits/g
s/§13\.1([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#modelling-choices-and-limits/g
s/§13\.2([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#modelling-choices-and-limits/g
s/§13\.3([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#modelling-choices-and-limits/g
s/§13\.4([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#modelling-choices-and-limits/g
s/§13\.5([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#modelling-choices-and-limits/g
s/§13\.6([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#modelling-choices-and-limits/g
s/§13\.7([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#modelling-choices-and-limits/g
s/§13\.8([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#modelling-choices-and-limits/g
s/§13\.9([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#modelling-choices-and-limits/g
s/§16\.1([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#the-exact-route/g
s/§16\.2([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#the-exact-route/g
s/§16\.3([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#the-exact-route/g
s/§16\.4([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#the-exact-route/g
s/§2\.1([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#the-drill-string-equations/g
s/§2\.2([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#the-drill-string-equations/g
s/§2\.3([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#rigid-body-and-elastic-motion/g
s/§2\.4([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#rigid-body-and-elastic-motion/g
s/§3\.1([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#modes-of-the-stepped-string/g
s/§3\.2([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#modes-of-the-stepped-string/g
s/§3\.3([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#modes-of-the-stepped-string/g
s/§3\.4([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#modes-of-the-stepped-string/g
s/§3\.5([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#modes-of-the-stepped-string/g
s/§3\.6([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#reduced-equations-of-motion/g
s/§4\.1([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#bit-rock-law/g
s/§4\.2([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#depth-of-cut-and-the-state-dependent-delay/g
s/§4\.3([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#velocity-weakening-friction/g
s/§4\.4([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#contact-loss-and-stick/g
s/§6\.1([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#linearisation/g
s/§6\.2([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#linearisation/g
s/§6\.3([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#linearisation/g
s/§6\.4([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#the-trivial-root-of-the-hook-model/g
s/§6\.5([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#characteristic-equation/g
s/§7\.1([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#the-modal-route-and-semi-discretization/g
s/§7\.2([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#the-modal-route-and-semi-discretization/g
s/§7\.3([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#the-modal-route-and-semi-discretization/g
s/§7\.4([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#the-modal-route-and-semi-discretization/g
s/§7\.5([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#the-modal-route-and-semi-discretization/g
s/§7\.6([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#the-modal-route-and-semi-discretization/g
s/§7\.7([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#w0_max-and-the-threshold-speed/g
s/§8\.1([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#model-variants/g
s/§8\.2([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#model-variants/g
s/§8\.3([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#model-variants/g
s/§8\.4([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#model-variants/g
s/§8\.5([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#top-boundary-conditions/g
s/§8\.6([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#model-variants/g
s/§10([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/parameters.md#the-default-set-rec/g
s/§13([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#modelling-choices-and-limits/g
s/§14([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#the-modal-route-and-semi-discretization/g
s/§15([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#why-the-defaults-are-what-they-are/g
s/§16([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#the-exact-route/g
s/§0([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#sources-and-confidence-tags/g
s/§1([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#conventions-and-notation/g
s/§2([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#the-drill-string-equations/g
s/§3([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#modes-of-the-stepped-string/g
s/§4([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#bit-rock-law/g
s/§5([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#steady-state/g
s/§6([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#linearisation/g
s/§7([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#the-modal-route-and-semi-discretization/g
s/§8([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#model-variants/g
s/§9([,/–-] ?§?[0-9]+(\.[0-9]+)?)*/docs\/model.md#top-boundary-conditions/g
s/VALIDATION\.md/docs\/validation.md/g
s/VALIDATION([^._A-Za-z])/docs\/validation.md\1/g
s/MODEL\.md/docs\/model.md/g
