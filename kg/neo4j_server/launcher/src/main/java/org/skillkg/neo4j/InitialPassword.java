package org.skillkg.neo4j;

import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import org.neo4j.configuration.Config;
import org.neo4j.configuration.GraphDatabaseSettings;
import org.neo4j.io.fs.DefaultFileSystemAbstraction;
import org.neo4j.io.fs.FileSystemAbstraction;
import org.neo4j.kernel.impl.security.User;
import org.neo4j.logging.NullLogProvider;
import org.neo4j.memory.EmptyMemoryTracker;
import org.neo4j.server.security.SecureHasher;
import org.neo4j.server.security.SystemGraphCredential;
import org.neo4j.server.security.auth.CommunitySecurityModule;
import org.neo4j.server.security.auth.FileUserRepository;

/**
 * Sets the initial password of the default user {@code neo4j} of a store that has never started.
 *
 * <p>Does what {@code neo4j-admin dbms set-initial-password} does: writes the initial-user file
 * ({@code data/dbms/auth.ini}) that the community security module reads when it creates the
 * system database. The password therefore holds from the very first Bolt connection: there is
 * no window in which {@code neo4j/neo4j} is accepted. Uses Neo4j-internal classes of the pinned
 * 5.26 version; a store that has already started is handled by {@link Users} instead.
 */
final class InitialPassword {
    private InitialPassword() {}

    /** Whether the store under {@code home} has no system database yet. */
    static boolean isFreshStore(Path home) {
        return !Files.exists(home.resolve("data").resolve("databases").resolve("system"));
    }

    /** Removes the initial-user file of {@code home}, if any. */
    static void remove(Path home) throws java.io.IOException {
        Config config = Config.newBuilder().set(GraphDatabaseSettings.neo4j_home, home).build();
        Files.deleteIfExists(CommunitySecurityModule.getInitialUserRepositoryFile(config));
    }

    /** Writes the initial-user file of {@code home} with {@code password}, change not required. */
    static void write(Path home, String password) throws java.io.IOException {
        Config config = Config.newBuilder().set(GraphDatabaseSettings.neo4j_home, home).build();
        try (FileSystemAbstraction fs = new DefaultFileSystemAbstraction()) {
            Path file = CommunitySecurityModule.getInitialUserRepositoryFile(config);
            Files.createDirectories(file.getParent());
            Files.deleteIfExists(file);
            FileUserRepository users =
                    new FileUserRepository(
                            fs, file, NullLogProvider.getInstance(), EmptyMemoryTracker.INSTANCE);
            SystemGraphCredential credential =
                    SystemGraphCredential.createCredentialForPassword(
                            password.getBytes(StandardCharsets.UTF_8), new SecureHasher());
            try {
                users.start();
                users.create(new User("neo4j", null, credential, false, false));
                users.shutdown();
            } catch (java.io.IOException e) {
                throw e;
            } catch (Exception e) {
                throw new java.io.IOException("cannot write the initial password file " + file, e);
            }
        }
    }
}
